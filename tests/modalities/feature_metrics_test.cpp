#include "modalities/rgb/feature_metrics.h"
#include "framework/config/config.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/modality/tokenizer.h"
#include "tests/test_support.h"

#include <torch/script.h>
#include <torch/torch.h>
#include <catch2/catch.hpp>

using namespace egom2p;
using Catch::Contains;

TEST_CASE("FVD: the Frechet distance of known Gaussians equals its closed form", "[unit][metrics]") {
  // Diagonal covariances: sum over dimensions of (m1 - m2)^2 + (s1 - s2)^2.
  Eigen::VectorXd m1(3), m2(3), s1(3), s2(3);
  m1 << 0, 1, 2;
  m2 << 1, 1, -1;
  s1 << 1, 2, 0.5;
  s2 << 3, 2, 1.5;
  Eigen::MatrixXd c1 = s1.cwiseAbs2().asDiagonal(), c2 = s2.cwiseAbs2().asDiagonal();
  const double expected = (m1 - m2).squaredNorm() + (s1 - s2).squaredNorm();  // (1 + 0 + 9) + (4 + 0 + 1)
  CHECK(rgb::frechet_distance(m1, c1, m2, c2) == Approx(expected).epsilon(1e-12));
  CHECK(expected == 15.0);
  // A full covariance against 4x itself: tr(C + 4C - 2 * 2C) = tr(C); against itself: 0; and
  // the distance is symmetric although C1 C2 != C2 C1.
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(4, 4);
  const Eigen::MatrixXd c = a * a.transpose() + Eigen::MatrixXd::Identity(4, 4);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(4);
  CHECK(rgb::frechet_distance(z, c, z, 4 * c) == Approx(c.trace()).epsilon(1e-9));
  CHECK(rgb::frechet_distance(z, c, z, c) == Approx(0).margin(1e-9));
  Eigen::MatrixXd b = Eigen::MatrixXd::Random(4, 4);
  const Eigen::MatrixXd d = b * b.transpose() + 0.5 * Eigen::MatrixXd::Identity(4, 4);
  CHECK(rgb::frechet_distance(z, c, z, d) == Approx(rgb::frechet_distance(z, d, z, c)).epsilon(1e-9));
  // A singular covariance (3 samples of 8 features: rank 2, as FVD of fewer clips than feature
  // dimensions always is) against itself: 0 to round-off, not the ~1e-9 per null eigenvalue that
  // a square root of their round-off would leave.
  const Eigen::MatrixXd samples = Eigen::MatrixXd::Random(3, 8);
  const Eigen::MatrixXd centred = samples.rowwise() - samples.colwise().mean();
  const Eigen::MatrixXd singular = centred.transpose() * centred / 2.0;
  const Eigen::VectorXd z8 = Eigen::VectorXd::Zero(8);
  CHECK(std::abs(rgb::frechet_distance(z8, singular, z8, singular)) < 1e-12);
  // Statistics: the mean and the n - 1 covariance.
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
  rgb::gaussian_statistics(torch::tensor({1.0, 2.0, 3.0, 4.0, 5.0, 0.0}).view({3, 2}), mean, cov);
  CHECK(mean(0) == Approx(3));
  CHECK(mean(1) == Approx(2));
  CHECK(cov(0, 0) == Approx(4));   // ((-2)^2 + 0 + 2^2) / 2
  CHECK(cov(1, 1) == Approx(4));   // (0 + 2^2 + (-2)^2) / 2
  CHECK(cov(0, 1) == Approx(-2));  // (0 + 0 + 2 * -2) / 2
  CHECK_THROWS_WITH(rgb::gaussian_statistics(torch::ones({1, 2}), mean, cov), Contains("at least 2 clips"));
}

TEST_CASE("FVD and LPIPS run end to end on small TorchScript networks", "[unit][metrics]") {
  test::TempDir dir;
  torch::manual_seed(0);
  // A "video feature network": per-clip channel means projected to 4 features.
  torch::jit::Module features("Features");
  features.register_parameter("w", torch::randn({3, 4}), false);
  features.define("def forward(self, x):\n  return torch.matmul(x.mean(dim=[1, 3, 4]), self.w)\n");
  const std::string fvd_path = (dir.path() / "fvd.pt").string();
  features.save(fvd_path);
  // A "perceptual distance": a scaled mean squared difference per frame pair.
  torch::jit::Module perceptual("Lpips");
  perceptual.register_parameter("s", torch::tensor(0.5), false);
  perceptual.define("def forward(self, a, b):\n  return ((a - b) ** 2).mean(dim=[1, 2, 3]) * self.s\n");
  const std::string lpips_path = (dir.path() / "lpips.pt").string();
  perceptual.save(lpips_path);

  const at::Tensor real = torch::rand({6, 4, 3, 8, 8}) * 2 - 1;
  const at::Tensor fake = (real + 0.3 * torch::randn(real.sizes())).clamp(-1, 1);
  const rgb::FeatureNetwork fnet(fvd_path, "FVD network"), lnet(lpips_path, "LPIPS network");
  CHECK(rgb::fvd(fnet, real, real, 4) == Approx(0).margin(1e-9));
  // The same as the Frechet distance of the features computed here.
  const at::Tensor w = features.attr("w").toTensor();
  Eigen::VectorXd m1, m2;
  Eigen::MatrixXd c1, c2;
  rgb::gaussian_statistics(torch::matmul(fake.mean({1, 3, 4}), w), m1, c1);
  rgb::gaussian_statistics(torch::matmul(real.mean({1, 3, 4}), w), m2, c2);
  const double expected = rgb::frechet_distance(m1, c1, m2, c2);
  CHECK(expected > 0);
  CHECK(rgb::fvd(fnet, fake, real, 4) == Approx(expected).epsilon(1e-5));
  CHECK(rgb::lpips(lnet, fake, real, 5) == Approx(0.5 * (fake - real).pow(2).mean().item<double>()).epsilon(1e-5));
  CHECK_THROWS_WITH(rgb::FeatureNetwork((dir.path() / "none.pt").string(), "FVD network"),
                    Contains("none.pt: no such TorchScript FVD network file"));

  // The rgb modality's learned metrics are these, for the networks named; others run none.
  const auto modality = ModalityRegistry::global().create("rgb");
  CHECK(modality->metric_networks() == std::vector<std::string>{"fvd", "lpips"});
  const ClipSignal f{fake, at::ones({6, 4}, at::kBool)}, r{real, at::ones({6, 4}, at::kBool)};
  const auto both = modality->network_metrics(f, r, {{"fvd", fvd_path}, {"lpips", lpips_path}});
  CHECK(both.at("fvd") == Approx(expected).epsilon(1e-5));
  CHECK(both.at("lpips") == Approx(rgb::lpips(lnet, fake, real)).epsilon(1e-6));
  CHECK(modality->network_metrics(f, r, {{"lpips", lpips_path}}).count("fvd") == 0);
  CHECK(modality->network_metrics(slice_signals(f, 0, 1), slice_signals(r, 0, 1), {{"fvd", fvd_path}}).empty());
  CHECK(ModalityRegistry::global().create("depth")->network_metrics(f, r, {{"fvd", fvd_path}}).empty());
}

TEST_CASE("FVD and LPIPS refuse networks and clips of the wrong shape", "[unit][metrics]") {
  test::TempDir dir;
  auto save = [&](const std::string& name, const std::string& source) {
    torch::jit::Module m(name);
    m.define(source);
    const std::string path = (dir.path() / (name + ".pt")).string();
    m.save(path);
    return path;
  };
  const at::Tensor clips = torch::rand({3, 2, 3, 4, 4}) * 2 - 1;
  // Features of 3 dimensions instead of [B, F].
  const rgb::FeatureNetwork unflat(save("Unflat", "def forward(self, x):\n  return x.mean(dim=[3, 4])\n"),
                                   "FVD network");
  CHECK_THROWS_WITH(rgb::fvd(unflat, clips, clips, 4), Contains("FVD network: expected [B, F] features, got 3 dims"));
  // One clip gives no covariance.
  const rgb::FeatureNetwork means(save("Means", "def forward(self, x):\n  return x.mean(dim=[1, 3, 4])\n"),
                                  "FVD network");
  CHECK_THROWS_WITH(rgb::fvd(means, clips.narrow(0, 0, 1), clips, 4),
                    Contains("FVD: features of at least 2 clips are needed (got 1 rows)"));
  CHECK(rgb::fvd(means, clips, clips, 4) == Approx(0).margin(1e-9));
  // LPIPS: clips of two shapes, and a network that returns one distance for a whole batch.
  const rgb::FeatureNetwork pairs(
      save("Pairs", "def forward(self, a, b):\n  return ((a - b) ** 2).mean(dim=[1, 2, 3])\n"), "LPIPS network");
  CHECK_THROWS_WITH(rgb::lpips(pairs, clips, clips.narrow(1, 0, 1), 4),
                    Contains("LPIPS: expected generated and real clips of one [N, T, 3, H, W] shape"));
  const rgb::FeatureNetwork total(save("Total", "def forward(self, a, b):\n  return ((a - b) ** 2).mean()\n"),
                                  "LPIPS network");
  CHECK_THROWS_WITH(rgb::lpips(total, clips, clips, 4), Contains("LPIPS network: 1 distances for 4 frame pairs"));
}

TEST_CASE("tokenizer.perceptual_network: the rgb tokenizer's loss gains the feature network's term",
          "[unit][metrics]") {
  test::TempDir dir;
  torch::jit::Module features("Features");
  features.define("def forward(self, x):\n    return torch.tanh(x[:, :, ::4, ::4])\n");
  const std::string path = (dir.path() / "features.pt").string();
  features.save(path);
  const std::vector<std::string> small{"modalities.rgb.tokenizer.channels=8",
                                       "modalities.rgb.tokenizer.perceptual_weight=0.5"};
  std::vector<std::string> with = small;
  with.push_back("modalities.rgb.tokenizer.perceptual_network=" + path);
  torch::manual_seed(1);
  const at::Tensor x = torch::rand({1, 16, 3, 64, 64}) * 2 - 1;
  torch::manual_seed(2);
  const TokenizerLoss plain = load_config("", small).modality("rgb").make_tokenizer()->loss(x, {});
  torch::manual_seed(2);  // the same weights
  const TokenizerLoss perceptual = load_config("", with).modality("rgb").make_tokenizer()->loss(x, {});
  CHECK(plain.stats.count("perceptual") == 0);
  REQUIRE(perceptual.stats.count("perceptual") == 1);
  CHECK(perceptual.stats.at("perceptual") > 0);
  CHECK(perceptual.total.item<double>() ==
        Approx(plain.total.item<double>() + 0.5 * perceptual.stats.at("perceptual")).epsilon(1e-5));
  std::vector<std::string> missing = small;
  missing.push_back("modalities.rgb.tokenizer.perceptual_network=" + (dir.path() / "nope.pt").string());
  CHECK_THROWS_WITH(load_config("", missing).modality("rgb").make_tokenizer(), Contains("nope.pt"));
}
