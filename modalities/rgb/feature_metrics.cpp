#include "modalities/rgb/feature_metrics.h"

#include "framework/runtime/error.h"
#include "models/torchscript_util.h"

#include <torch/script.h>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>

namespace egom2p::rgb {
namespace {

// Square roots of a symmetric PSD matrix's eigenvalues, those within round-off of 0 taken as 0.
// Covariances of fewer clips than feature dimensions are singular (FVD's usual case), and the
// square root would turn a null eigenvalue's round-off (~1e-17) into ~1e-9 of distance.
Eigen::VectorXd psd_sqrt_eigenvalues(const Eigen::VectorXd& eigenvalues) {
  if (eigenvalues.size() == 0) return eigenvalues;
  const double tol = eigenvalues.cwiseAbs().maxCoeff() * static_cast<double>(eigenvalues.size()) *
                     std::numeric_limits<double>::epsilon();
  return eigenvalues.unaryExpr([tol](double v) { return v > tol ? std::sqrt(v) : 0.0; });
}

Eigen::MatrixXd symmetric_sqrt(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m);
  return eig.eigenvectors() * psd_sqrt_eigenvalues(eig.eigenvalues()).asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

double frechet_distance(const Eigen::VectorXd& mu1, const Eigen::MatrixXd& cov1, const Eigen::VectorXd& mu2,
                        const Eigen::MatrixXd& cov2) {
  EGOM2P_CHECK(mu1.size() == mu2.size() && cov1.rows() == mu1.size() && cov1.cols() == mu1.size() &&
                   cov2.rows() == mu2.size() && cov2.cols() == mu2.size(),
               DataError, "Frechet distance: statistics of {} and {} features", mu1.size(), mu2.size());
  const Eigen::MatrixXd s1 = symmetric_sqrt(cov1);
  const Eigen::MatrixXd inner = s1 * cov2 * s1;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (inner + inner.transpose()));
  const double trace_sqrt = psd_sqrt_eigenvalues(eig.eigenvalues()).sum();
  return (mu1 - mu2).squaredNorm() + cov1.trace() + cov2.trace() - 2.0 * trace_sqrt;
}

void gaussian_statistics(const at::Tensor& features, Eigen::VectorXd& mean, Eigen::MatrixXd& cov) {
  EGOM2P_CHECK(features.dim() == 2 && features.size(0) >= 2, DataError,
               "FVD: features of at least 2 clips are needed (got {} rows)",
               features.dim() == 2 ? features.size(0) : 0);
  const at::Tensor f = features.to(at::kDouble).contiguous();
  const int64_t n = f.size(0), d = f.size(1);
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> x(f.data_ptr<double>(),
                                                                                                   n, d);
  mean = x.colwise().mean().transpose();
  const Eigen::MatrixXd centred = x.rowwise() - mean.transpose();
  cov = centred.transpose() * centred / static_cast<double>(n - 1);
}

struct FeatureNetwork::Impl {
  mutable torch::jit::Module module;
  std::string path;
};

FeatureNetwork::FeatureNetwork(const std::string& path, const std::string& role)
    : impl_(std::make_unique<Impl>(Impl{models::load_torchscript(path, role), path})) {}
FeatureNetwork::~FeatureNetwork() = default;

namespace {
at::Tensor as_tensor(const c10::IValue& v, const std::string& path) {
  EGOM2P_CHECK(v.isTensor(), DataError, "{}: the network returned no tensor", path);
  return v.toTensor().to(at::kFloat).cpu();
}
}  // namespace

at::Tensor FeatureNetwork::operator()(const at::Tensor& a) const {
  torch::NoGradGuard no_grad;
  return as_tensor(impl_->module.forward({a}), impl_->path);
}

at::Tensor FeatureNetwork::operator()(const at::Tensor& a, const at::Tensor& b) const {
  torch::NoGradGuard no_grad;
  return as_tensor(impl_->module.forward({a, b}), impl_->path);
}

double fvd(const FeatureNetwork& net, const at::Tensor& generated, const at::Tensor& real, int64_t batch) {
  auto features = [&](const at::Tensor& clips) {
    std::vector<at::Tensor> out;
    for (int64_t s = 0; s < clips.size(0); s += batch) {
      const at::Tensor f = net(clips.narrow(0, s, std::min(batch, clips.size(0) - s)).to(at::kFloat).contiguous());
      EGOM2P_CHECK(f.dim() == 2, DataError, "FVD network: expected [B, F] features, got {} dims", f.dim());
      out.push_back(f);
    }
    return at::cat(out);
  };
  Eigen::VectorXd m1, m2;
  Eigen::MatrixXd c1, c2;
  gaussian_statistics(features(generated), m1, c1);
  gaussian_statistics(features(real), m2, c2);
  return frechet_distance(m1, c1, m2, c2);
}

double lpips(const FeatureNetwork& net, const at::Tensor& generated, const at::Tensor& real, int64_t batch) {
  EGOM2P_CHECK(generated.sizes() == real.sizes() && generated.dim() == 5, DataError,
               "LPIPS: expected generated and real clips of one [N, T, 3, H, W] shape");
  const at::Tensor a = generated.flatten(0, 1).to(at::kFloat), b = real.flatten(0, 1).to(at::kFloat);
  double sum = 0;
  for (int64_t s = 0; s < a.size(0); s += batch) {
    const int64_t n = std::min(batch, a.size(0) - s);
    const at::Tensor d = net(a.narrow(0, s, n).contiguous(), b.narrow(0, s, n).contiguous()).reshape({-1});
    EGOM2P_CHECK(d.numel() == n, DataError, "LPIPS network: {} distances for {} frame pairs", d.numel(), n);
    sum += d.sum().item<double>();
  }
  return sum / static_cast<double>(a.size(0));
}

}  // namespace egom2p::rgb
