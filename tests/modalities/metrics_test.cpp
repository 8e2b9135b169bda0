// Camera and gaze metrics on hand-made inputs with known answers, and on the real TUM files.
#include "data/adapters/adapter_util.h"
#include "framework/io/npy_file.h"
#include "framework/modality/clip_signal.h"
#include "framework/runtime/error.h"
#include "modalities/cam/cam_metrics.h"
#include "modalities/depth/depth_metrics.h"
#include "modalities/gaze/gaze_metrics.h"
#include "modalities/rgb/rgb_metrics.h"
#include "models/modality_bases.h"
#include "models/ssim.h"
#include "tests/test_support.h"

#include <ATen/ATen.h>
#include <Eigen/Geometry>

#include <cmath>

using namespace egom2p;
using Catch::Matchers::Contains;

namespace {

Eigen::Matrix4d pose(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
  p.topLeftCorner<3, 3>() = r;
  p.topRightCorner<3, 1>() = t;
  return p;
}

// A curvy 3D walk with turning cameras.
std::vector<Eigen::Matrix4d> walk(int n) {
  std::vector<Eigen::Matrix4d> out;
  for (int i = 0; i < n; ++i) {
    const double t = 0.1 * i;
    out.push_back(pose(Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                           Eigen::AngleAxisd(0.1 * std::sin(t), Eigen::Vector3d::UnitX()).toRotationMatrix(),
                       Eigen::Vector3d(std::sin(t), 0.2 * t, std::cos(0.7 * t))));
  }
  return out;
}

}  // namespace

TEST_CASE("cam metrics: a rotated, translated, scaled copy has ATE 0 after Sim(3) only", "[unit][metrics]") {
  const auto gt = walk(60);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(4, -2, 1);
  const double s = 0.4;  // e.g. monocular scale
  std::vector<Eigen::Matrix4d> est;
  for (const auto& p : gt) est.push_back(pose(r * p.topLeftCorner<3, 3>(), s * r * p.topRightCorner<3, 1>() + t));
  const cam::TrajectoryErrors e = cam::trajectory_errors(gt, est, cam::Alignment::kSim3);
  CHECK(e.ate.rmse < 1e-9);
  CHECK(e.rte.rmse < 1e-9);
  CHECK(e.rre.rmse < 1e-9);
  CHECK(e.alignment.scale == Approx(1 / s));
  CHECK(cam::ate(gt, est, cam::Alignment::kSE3) > 0.05);  // SE(3) cannot undo the scale
  CHECK(cam::ate(gt, est, cam::Alignment::kNone) > 1.0);
  CHECK(cam::rre_deg(gt, est, cam::Alignment::kSE3) < 1e-9);  // relative rotations are untouched
}

TEST_CASE("cam metrics: known per-step errors give the expected RTE and RRE", "[unit][metrics]") {
  const auto gt = walk(40);
  // Each estimated step carries an extra 0.5 degree about z and 2 cm along the camera's x.
  const double extra = 0.5 * M_PI / 180;
  const Eigen::Matrix4d err =
      pose(Eigen::AngleAxisd(extra, Eigen::Vector3d::UnitZ()).toRotationMatrix(), Eigen::Vector3d(0.02, 0, 0));
  std::vector<Eigen::Matrix4d> est{gt[0]};
  for (size_t i = 1; i < gt.size(); ++i) est.push_back(est.back() * (geometry::invert_rigid(gt[i - 1]) * gt[i]) * err);
  const cam::TrajectoryErrors e = cam::trajectory_errors(gt, est, cam::Alignment::kNone);
  REQUIRE(e.rre_deg.size() == 39);
  for (double x : e.rre_deg) CHECK(x == Approx(0.5).epsilon(1e-9));
  for (double x : e.rte_m) CHECK(x == Approx(0.02).epsilon(1e-9));
  CHECK(e.rte.rmse == Approx(0.02));
  CHECK(e.ate_m[0] == Approx(0).margin(1e-12));
  CHECK(e.ate.max > 0.1);  // the drift accumulates
  const cam::ErrorStats s = cam::error_stats({1, 2, 3, 4});
  CHECK(s.median == 2.5);
  CHECK(s.rmse == Approx(std::sqrt(7.5)));
  CHECK(s.std == Approx(std::sqrt(1.25)));
  CHECK_THROWS_AS(cam::parse_alignment("sim4"), UsageError);
  CHECK_THROWS_AS(cam::trajectory_errors({gt[0]}, {gt[0]}, cam::Alignment::kNone), DataError);
}

TEST_CASE("cam metrics: association by nearest timestamp within max_dt", "[unit][metrics]") {
  const std::vector<double> gt{0.00, 0.01, 0.02, 0.03, 0.50, 0.51};
  const std::vector<double> est{0.004, 0.006, 0.031, 0.2, 0.502};
  const auto pairs = cam::associate(gt, est, 0.005);
  REQUIRE(pairs.size() == 4);
  CHECK(pairs[0] == std::pair<size_t, size_t>{0, 0});
  CHECK(pairs[1] == std::pair<size_t, size_t>{1, 1});  // 0.006 is nearer 0.01
  CHECK(pairs[2] == std::pair<size_t, size_t>{3, 2});
  CHECK(pairs[3].second == 4);  // 0.2 has no partner
}

TEST_CASE("cam metrics: RPE pairs for delta > 1, consecutive as evo's default or all of them", "[unit][metrics]") {
  // Poses along x at 0, 1, 2, 3, 4 m; the estimate moves 1.5 m per frame instead.
  std::vector<Eigen::Matrix4d> gt, est;
  for (int i = 0; i < 5; ++i) {
    Eigen::Matrix4d g = Eigen::Matrix4d::Identity(), e = Eigen::Matrix4d::Identity();
    g(0, 3) = i;
    e(0, 3) = 1.5 * i;
    gt.push_back(g);
    est.push_back(e);
  }
  const cam::TrajectoryErrors consecutive = cam::trajectory_errors(gt, est, cam::Alignment::kNone, 2);
  CHECK(consecutive.rte.count == 2);           // (0, 2), (2, 4)
  CHECK(consecutive.rte.rmse == Approx(1.0));  // 3 m against 2 m
  const cam::TrajectoryErrors all = cam::trajectory_errors(gt, est, cam::Alignment::kNone, 2, true);
  CHECK(all.rte.count == 3);  // (0, 2), (1, 3), (2, 4)
  CHECK(all.rte.rmse == Approx(1.0));
  CHECK(cam::trajectory_errors(gt, est, cam::Alignment::kNone, 1).rte.count == 4);
}

TEST_CASE("cam metrics: association as evo's, two poses may share their nearest", "[unit][metrics]") {
  // The estimate is the shorter: each of its poses takes the nearest ground truth within 10 ms.
  const std::vector<double> gt{0.0, 0.5, 1.0, 1.5};
  const std::vector<double> est{0.004, 0.006, 1.0};
  using Pairs = std::vector<std::pair<size_t, size_t>>;
  CHECK(cam::associate(gt, est, 0.01) == Pairs{{0, 0}, {0, 1}, {2, 2}});
  // The ground truth is the shorter: its poses pick from the estimate, the earlier of two equally
  // near (0.25 between 0 and 0.5); 2.0 has none within 0.3 s.
  CHECK(cam::associate({0.25, 2.0, 3.0}, {0.0, 0.5, 1.0, 2.9, 4.0}, 0.3) == Pairs{{0, 0}, {2, 3}});
}

TEST_CASE("cam metrics: real TUM fr1/xyz RGBDSLAM estimate against its ground truth", "[unit][metrics][realdata]") {
  const std::string gt_path = test::realdata("trajectories/tum_fr1_xyz_groundtruth.txt");
  const std::string est_path = test::realdata("trajectories/tum_fr1_xyz_rgbdslam_estimate.txt");
  if (gt_path.empty() || est_path.empty()) return;
  const PoseStream gt = data::read_tum_trajectory(gt_path, {});
  const PoseStream est = data::read_tum_trajectory(est_path, {});
  const cam::TrajectoryComparison c =
      cam::compare_trajectories(gt, est, cam::Alignment::kSim3, 0.01, 1, false, "gt", "est");
  CHECK(c.matched > 700);
  const cam::TrajectoryErrors& r = c.errors;
  // evo_ape tum -as on the same files (tests/fixtures/evo/make_reference.py); the RGB-D estimate
  // is metric, so Sim(3) finds a scale near 1.
  CHECK(r.ate.rmse == Approx(0.0133893849042).epsilon(1e-7));
  CHECK(r.alignment.scale == Approx(1).margin(0.02));
  const cam::TrajectoryComparison raw =
      cam::compare_trajectories(gt, est, cam::Alignment::kNone, 0.01, 1, false, "gt", "est");
  CHECK(raw.matched == c.matched);
  CHECK(raw.errors.ate.rmse > r.ate.rmse);
}

TEST_CASE("cam metrics: trajectories that share under 3 timestamps are refused, naming both", "[unit][metrics]") {
  PoseStream gt, est;
  for (int i = 0; i < 5; ++i) {
    gt.t.push_back(i * 0.1);
    est.t.push_back(i * 0.1 + (i < 2 ? 0.0 : 0.03));  // only the first two within 10 ms
    gt.world_from_cam.push_back(Eigen::Matrix4d::Identity());
    est.world_from_cam.push_back(Eigen::Matrix4d::Identity());
  }
  CHECK_THROWS_WITH(cam::compare_trajectories(gt, est, cam::Alignment::kSim3, 0.01, 1, false, "a.txt", "b.txt"),
                    Catch::Contains("a.txt and b.txt: only 2 poses match within --max-dt 0.01 s"));
  CHECK(cam::compare_trajectories(gt, est, cam::Alignment::kNone, 0.06, 1, false, "a.txt", "b.txt").matched == 5);
}

TEST_CASE("gaze mse: only valid frames count", "[unit][metrics]") {
  at::Tensor gt = at::full({2, 4, 2}, 0.5);
  at::Tensor pred = gt.clone();
  pred[0][1][0] = 0.6;            // error 0.1 in x on a valid frame
  pred[1][2][1] = std::nanf("");  // garbage on an invalid frame
  at::Tensor valid = at::ones({2, 4}, at::kBool);
  valid[1][2] = false;
  CHECK(gaze::mse(pred, gt, valid) == Approx(0.01 / 14));
  CHECK_THROWS_AS(gaze::mse(pred, gt, at::zeros({2, 4}, at::kBool)), DataError);
  // Per axis: the x error over the 7 valid frames; y has none (its one error is on an invalid frame).
  CHECK(gaze::mse_axis(pred, gt, valid, 0) == Approx(0.01 / 7));
  CHECK(gaze::mse_axis(pred, gt, valid, 1) == 0.0);
  pred[1][0][1] = 0.2;  // error 0.3 in y on a valid frame
  const double x = gaze::mse_axis(pred, gt, valid, 0), y = gaze::mse_axis(pred, gt, valid, 1);
  CHECK(y == Approx(0.09 / 7));
  CHECK(gaze::mse(pred, gt, valid) == Approx((x + y) / 2));
  CHECK_THROWS_AS(gaze::mse_axis(pred, gt, valid, 2), DataError);
  CHECK_THROWS_WITH(gaze::mse_axis(pred, gt, valid, 2), "gaze mse: axis must be 0 (x) or 1 (y), got 2");
}

TEST_CASE("depth metrics: the per-sequence alignment recovers a known scale and shift exactly", "[unit][metrics]") {
  at::manual_seed(0);
  const at::Tensor gt = at::rand({4, 1, 8, 8}, at::kDouble) * 4 + 1;  // metres
  const at::Tensor disparity = (gt.reciprocal() + 0.1) / 2.5;         // 2.5 p - 0.1 = 1 / gt, p > 0
  const at::Tensor valid = at::ones({4, 1, 8, 8}, at::kBool);
  const depth::ScaleShift a = depth::fit_disparity_scale_shift(disparity, gt, valid);
  CHECK(a.scale == Approx(2.5).epsilon(1e-12));
  CHECK(a.shift == Approx(-0.1).epsilon(1e-12));
  const depth::DepthErrors e = depth::sequence_depth_errors(disparity, gt, valid);
  CHECK(e.abs_rel == Approx(0).margin(1e-12));
  CHECK(e.delta1 == 1.0);
  CHECK(e.frames == 4);
  // A constant disparity: only the shift is determined, the best constant 1 / gt mean.
  const depth::ScaleShift c = depth::fit_disparity_scale_shift(
      at::ones({1, 3}), at::tensor({1.0, 0.5, 0.25}, at::kDouble).view({1, 3}), at::ones({1, 3}, at::kBool));
  CHECK(c.scale == 0.0);
  CHECK(c.shift == Approx((1.0 + 2.0 + 4.0) / 3.0));
  CHECK_THROWS_WITH(depth::fit_disparity_scale_shift(at::ones({1, 3}), at::ones({1, 3}), at::zeros({1, 3}, at::kBool)),
                    Contains("valid pixels"));
}

TEST_CASE("depth metrics: AbsRel and delta on a hand-made case", "[unit][metrics]") {
  // Disparity p = 1, 2, 3 against gt 1, 0.5, 0.25 m (1 / gt = 1, 2, 4): least squares gives
  // s = 1.5, t = -2/3, so depths 6/5, 3/7, 6/23; one more pixel is beyond max depth and ignored.
  const at::Tensor p = at::tensor({1.0, 2.0, 3.0, 7.0}, at::kDouble).view({1, 4});
  const at::Tensor gt = at::tensor({1.0, 0.5, 0.25, 50.0}, at::kDouble).view({1, 4});
  const depth::DepthErrors e = depth::sequence_depth_errors(p, gt, {}, /*max_depth=*/10);
  CHECK(e.alignment.scale == Approx(1.5));
  CHECK(e.alignment.shift == Approx(-2.0 / 3));
  CHECK(e.abs_rel == Approx((0.2 + (0.5 - 3.0 / 7) / 0.5 + (6.0 / 23 - 0.25) / 0.25) / 3));
  CHECK(e.delta1 == 1.0);  // ratios 1.2, 1.17, 1.04
  // Two frames, per-frame averaging: s = 1.25, t = -0.125 fit frame 0 exactly (depth 2) and give
  // frame 1 a depth of 16/3 against 4 and 8: AbsRel 1/3 and no pixel within 1.25 there.
  const at::Tensor p2 = at::tensor({0.5, 0.5, 0.25, 0.25}, at::kDouble).view({2, 2});
  const at::Tensor gt2 = at::tensor({2.0, 2.0, 4.0, 8.0}, at::kDouble).view({2, 2});
  const depth::DepthErrors e2 = depth::sequence_depth_errors(p2, gt2, at::ones({2, 2}, at::kBool));
  CHECK(e2.frames == 2);
  CHECK(e2.alignment.scale == Approx(1.25));
  CHECK(e2.abs_rel == Approx(1.0 / 6));
  CHECK(e2.delta1 == Approx(0.5));
}

TEST_CASE("depth metrics: DepthCrafter's clips, of the prediction and of the aligned depth", "[unit][metrics]") {
  // 1 / gt = 0.1, 0.1, 10 against p = 1, 2, 3: s = 4.95, t = -6.5. Pixel 0's aligned disparity
  // is -1.55: depth 1 / 1e-3 = 1000 m, clipped to the maximum depth 20 m (AbsRel 1, not 99).
  const at::Tensor gt = at::tensor({10.0, 10.0, 0.1}, at::kDouble).view({1, 3});
  const depth::DepthErrors e =
      depth::sequence_depth_errors(at::tensor({1.0, 2.0, 3.0}, at::kDouble).view({1, 3}), gt, {}, 20);
  CHECK(e.alignment.scale == Approx(4.95));
  CHECK(e.alignment.shift == Approx(-6.5));
  CHECK(e.abs_rel == Approx((1.0 + (10 - 1 / 3.4) / 10 + (1 / 8.35 - 0.1) / 0.1) / 3));
  CHECK(e.delta1 == Approx(1.0 / 3));  // 1/8.35 m against 0.1 m: ratio 1.198
  // A prediction of 0 enters the fit as 1e-3.
  const at::Tensor gt2 = at::tensor({1.0, 0.5, 0.25}, at::kDouble).view({1, 3});
  const depth::DepthErrors z =
      depth::sequence_depth_errors(at::tensor({0.0, 1.0, 2.0}, at::kDouble).view({1, 3}), gt2, {}, 10);
  const double p0 = 1e-3, pm = (p0 + 3.0) / 3, ym = 7.0 / 3;
  const double s = ((p0 - pm) * (1 - ym) + (1 - pm) * (2 - ym) + (2 - pm) * (4 - ym)) /
                   ((p0 - pm) * (p0 - pm) + (1 - pm) * (1 - pm) + (2 - pm) * (2 - pm));
  CHECK(z.alignment.scale == Approx(s).epsilon(1e-12));
  CHECK(z.alignment.shift == Approx(ym - s * pm).epsilon(1e-12));
  CHECK(z.alignment.scale != Approx(1.5).epsilon(1e-6));  // the unclipped fit's
}

TEST_CASE("depth metrics on arrays: 0 is invalid, a depth prediction becomes 1 / d, shapes must agree",
          "[unit][metrics]") {
  // gt depths 1, 1/2, 1/3 m (disparity 1, 2, 3) and an invalid 0, [T, 1, H, W] as DepthCrafter
  // ships them; predicted disparity 1, 2, 4 (and 9 where gt is 0): the fit over the three valid
  // pixels is s = 3 / (14 / 3) = 9 / 14, t = 2 - s 7 / 3 = 1 / 2, so depths 7/8, 14/25, 14/43.
  const at::Tensor gt = at::tensor({1.0, 0.5, 1.0 / 3, 0.0}, at::kDouble).view({1, 1, 2, 2});
  const at::Tensor disparity = at::tensor({1.0, 2.0, 4.0, 9.0}, at::kFloat).view({1, 2, 2});
  using depth::PredictionSpace;
  const depth::DepthErrors e = depth::array_depth_errors(gt, disparity, PredictionSpace::kDisparity, 10, "g", "p");
  CHECK(e.alignment.scale == Approx(9.0 / 14));
  CHECK(e.alignment.shift == Approx(0.5));
  CHECK(e.abs_rel == Approx((0.125 + 0.12 + 1.0 / 43) / 3));
  CHECK(e.delta1 == 1.0);  // ratios 1.14, 1.12, 1.02
  // The same prediction as depth 1 / p: identical numbers.
  const depth::DepthErrors d =
      depth::array_depth_errors(gt, disparity.reciprocal(), PredictionSpace::kDepth, 10, "g", "p");
  CHECK(d.abs_rel == Approx(e.abs_rel).epsilon(1e-6));
  CHECK_THROWS_WITH(
      depth::array_depth_errors(gt, disparity.view({1, 4}), PredictionSpace::kDisparity, 10, "g.npy", "p.npy"),
      Contains("p.npy") && Contains("[T, H, W]"));
  CHECK_THROWS_WITH(
      depth::array_depth_errors(gt, disparity.view({1, 1, 4}), PredictionSpace::kDisparity, 10, "g.npy", "p.npy"),
      Contains("g.npy is 1 x 2 x 2 but p.npy is 1 x 1 x 4"));
  CHECK_THROWS_WITH(
      depth::array_depth_errors(at::zeros({1, 2, 2}), disparity, PredictionSpace::kDisparity, 10, "g.npy", "p.npy"),
      Contains("g.npy: no pixel"));
  CHECK_THROWS_WITH(depth::array_depth_errors(gt, disparity * NAN, PredictionSpace::kDisparity, 10, "g.npy", "p.npy"),
                    Contains("p.npy: the prediction has a non-finite value"));
}

TEST_CASE("rgb metrics: PSNR of a known offset, SSIM of identical frames", "[unit][metrics]") {
  at::manual_seed(1);
  const at::Tensor gt = (at::randint(20, 230, {2, 3, 16, 16}).to(at::kFloat)) / 127.5 - 1;
  const rgb::VideoErrors same = rgb::video_errors(gt, gt);
  CHECK(same.psnr == 100.0);  // capped: identical frames
  CHECK(same.ssim == Approx(1.0));
  const rgb::VideoErrors off = rgb::video_errors(gt + 10.0 / 127.5, gt);  // 10 grey levels everywhere
  CHECK(off.psnr == Approx(20 * std::log10(255.0 / 10)).epsilon(1e-4));
  // A constant offset d leaves variances and covariance alone: SSIM is the mean luminance term
  // (2 ux uy + C1) / (ux^2 + uy^2 + C1), 1 - (d^2 / (ux^2 + uy^2 + C1)) to first order.
  const at::Tensor x = (gt + 1) * 127.5, ux = at::avg_pool2d(x, 11, 1);  // a window mean
  CHECK(off.ssim < 1.0);
  CHECK(off.ssim > 1 - 100.0 / (2 * ux.min().item<double>() * ux.min().item<double>()));
  // A flat grey 100 against 110: every window's variances and covariance are 0, so SSIM is the
  // luminance term alone, (2 * 100 * 110 + C1) / (100^2 + 110^2 + C1) with C1 = (0.01 * 255)^2.
  const at::Tensor flat = at::full({1, 3, 16, 16}, 100.0 / 127.5 - 1);
  const double c1 = (0.01 * 255) * (0.01 * 255);
  const rgb::VideoErrors grey = rgb::video_errors(flat + 10.0 / 127.5, flat);
  // Within 1e-4: the fp32 window variances, E[x^2] - E[x]^2 at 1e4 grey^2, cancel to ~1e-3, against C2 = 58.5.
  CHECK(grey.ssim == Approx((2 * 100.0 * 110 + c1) / (100.0 * 100 + 110.0 * 110 + c1)).epsilon(1e-4));
}

TEST_CASE("rgb metrics: SSIM equals scikit-image's on textured frames", "[unit][metrics]") {
  // tests/fixtures/ssim/make_fixture.py: structural_similarity(channel_axis=0, data_range=255,
  // gaussian_weights=True, sigma=1.5, use_sample_covariance=True) of four 3 x 40 x 56 pairs
  // (noise, shifts), SSIM from 0.33 to 0.98.
  const auto cases = read_npz(std::string(EGOM2P_SOURCE_DIR) + "/tests/fixtures/ssim/ssim_cases.npz");
  const at::Tensor a = cases.at("a").to(at::kFloat), b = cases.at("b").to(at::kFloat);
  const at::Tensor expected = cases.at("ssim");
  REQUIRE(a.size(0) == 4);
  const at::Tensor got = models::ssim(a, b, 255.0).to(at::kDouble);
  for (int64_t i = 0; i < a.size(0); ++i) {
    INFO("case " << i);
    CHECK(got[i].item<double>() == Approx(expected[i].item<double>()).margin(2e-6));
  }
  // The metric's path: frames on [-1, 1], averaged over the video's frames.
  const rgb::VideoErrors e = rgb::video_errors(a / 127.5 - 1, b / 127.5 - 1);
  CHECK(e.ssim == Approx(expected.mean().item<double>()).margin(2e-6));
}

namespace {
class PlainStream final : public models::SequenceModalityBase {
 public:
  PlainStream() : SequenceModalityBase(2) { set_profile(Profile::kTiny); }
  std::string name() const override { return "plain"; }
};
}  // namespace

TEST_CASE("a stream plugin without metrics of its own: MSE and RMSE over valid frames, the clip mean baseline",
          "[unit][metrics]") {
  const PlainStream m;
  // Clip 0 off by 0.1 in both channels except an invalid frame off by 5; clip 1 off by 0.3 in one.
  at::Tensor gt = at::rand({2, 60, 2});
  at::Tensor pred = gt.clone();
  pred[0] += 0.1;
  pred[0][7] += 5;
  pred[1].select(1, 0) += 0.3;
  at::Tensor valid = at::ones({2, 60}, at::kBool);
  valid[0][7] = false;
  const auto r = m.metrics({pred, {}}, {gt, valid});
  CHECK(r.at("mse") == Approx((0.01 + 0.09 / 2) / 2).epsilon(1e-5));
  CHECK(r.at("rmse") == Approx((0.1 + std::sqrt(0.045)) / 2).epsilon(1e-5));
  CHECK_THROWS_WITH(m.metrics({pred, {}}, {gt, at::zeros({2, 60}, at::kBool)}), Contains("a clip has no valid frame"));
  CHECK_THROWS_WITH(m.metrics({pred.narrow(2, 0, 1), {}}, {gt, valid}), Contains("expected [N, 60, 2]"));
  const auto baselines = m.baselines({gt, valid});
  REQUIRE(baselines.size() == 1);
  CHECK(baselines[0].first == "per-clip mean");
  const at::Tensor mean0 = gt[0].index({valid[0]}).mean(0);
  CHECK(baselines[0].second.values[0][30].allclose(mean0));
  CHECK(baselines[0].second.values[1][0].allclose(gt[1].mean(0)));
}

TEST_CASE("a stream plugin without loose footage says so", "[unit][metrics]") {
  const PlainStream plain;
  CHECK_THROWS_WITH(plain.read_footage("walk.mp4", {}), Contains("walk.mp4: modality 'plain' reads no loose footage"));
}
