#pragma once
// Learned video metrics (design.md §11) on networks the user supplies as TorchScript:
// FVD = the Frechet distance between Gaussians fitted to a feature network's embeddings of the
// real and the generated clips (I3D in the paper; covariances with n - 1), and LPIPS = a
// network's perceptual distance of each generated frame to its real one, averaged.
// Conventions of the networks:
//   FVD:   forward(x: [B, T, 3, H, W] float in [-1, 1]) -> [B, F] features
//   LPIPS: forward(a, b: [B, 3, H, W] float in [-1, 1]) -> [B] (or [B, 1, 1, 1]) distances

#include <ATen/core/Tensor.h>
#include <Eigen/Core>

#include <memory>
#include <string>

namespace egom2p::rgb {

/// |mu1 - mu2|^2 + tr(C1 + C2 - 2 (C1 C2)^(1/2)); the trace of the square root is computed as
/// that of (C1^(1/2) C2 C1^(1/2))^(1/2), which is symmetric, so an eigen-decomposition suffices.
double frechet_distance(const Eigen::VectorXd& mu1, const Eigen::MatrixXd& cov1, const Eigen::VectorXd& mu2,
                        const Eigen::MatrixXd& cov2);

/// Mean and (n - 1) covariance of the rows of [N, F] features; DataError for N < 2.
void gaussian_statistics(const at::Tensor& features, Eigen::VectorXd& mean, Eigen::MatrixXd& cov);

/// A TorchScript feature network, loaded once.
class FeatureNetwork {
 public:
  FeatureNetwork(const std::string& path, const std::string& role);
  ~FeatureNetwork();
  /// forward(inputs...) as a float tensor on the CPU.
  at::Tensor operator()(const at::Tensor& a) const;
  at::Tensor operator()(const at::Tensor& a, const at::Tensor& b) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// FVD of generated against real clips ([N, T, 3, H, W] each, N >= 2), features in batches.
double fvd(const FeatureNetwork& net, const at::Tensor& generated, const at::Tensor& real, int64_t batch = 8);
/// LPIPS averaged over every frame of [N, T, 3, H, W] clips.
double lpips(const FeatureNetwork& net, const at::Tensor& generated, const at::Tensor& real, int64_t batch = 16);

}  // namespace egom2p::rgb
