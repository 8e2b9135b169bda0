// The trajectory files evo reads (TUM, KITTI, EuRoC) against evo's own numbers: the real
// trajectories of the real-data folder, whose expected statistics tests/fixtures/evo/
// make_reference.py printed with evo's metric code (evo_ape / evo_rpe defaults: max_diff 0.01 s,
// RPE delta 1 frame, consecutive pairs); KITTI 00 ORB-SLAM's APE is also evo's published result
// (test/data/res_files/orb_ape.zip: rmse 1.3034497145650266, SE(3) Umeyama).
#include "data/trajectory_files.h"
#include "framework/runtime/error.h"
#include "modalities/cam/cam_metrics.h"
#include "tests/test_support.h"

#include <catch2/catch.hpp>

namespace egom2p {
namespace {

struct EvoStats {
  double rmse, mean, max;
};

void check_stats(const cam::ErrorStats& s, const EvoStats& evo) {
  CHECK(s.rmse == Approx(evo.rmse).epsilon(1e-7));
  CHECK(s.mean == Approx(evo.mean).epsilon(1e-7));
  CHECK(s.max == Approx(evo.max).epsilon(1e-7));
}

struct EvoCase {
  const char* gt;
  const char* est;
  data::TrajectoryFormat format;
  cam::Alignment alignment;
  size_t pairs;
  EvoStats ate, rte, rre;
};

void check_case(const EvoCase& c) {
  cam::TrajectoryFileRequest request;
  request.gt = test::realdata(std::string("trajectories/") + c.gt);
  request.est = test::realdata(std::string("trajectories/") + c.est);
  if (request.gt.empty() || request.est.empty()) return;
  request.format = c.format;
  request.alignment = c.alignment;
  const cam::TrajectoryComparison r = cam::compare_trajectory_files(request);
  INFO(c.est << " " << cam::to_string(c.alignment));
  CHECK(r.matched == c.pairs);
  check_stats(r.errors.ate, c.ate);
  check_stats(r.errors.rte, c.rte);
  check_stats(r.errors.rre, c.rre);
}

using cam::Alignment;
using data::TrajectoryFormat;

TEST_CASE("trajectory files: TUM pairs give evo's APE / RPE", "[unit][metrics][realdata]") {
  check_case({"tum_fr1_xyz_groundtruth.txt",
              "tum_fr1_xyz_rgbdslam_estimate.txt",
              TrajectoryFormat::kTum,
              Alignment::kSim3,
              785,
              {0.0133893849042, 0.0119868896249, 0.0348461448523},
              {0.00580569456312, 0.0048472459269, 0.0210270818825},
              {0.353613161045, 0.30030658114, 1.63329606233}});
  check_case({"tum_fr1_xyz_groundtruth.txt",
              "tum_fr1_xyz_rgbdslam_estimate.txt",
              TrajectoryFormat::kTum,
              Alignment::kSE3,
              785,
              {0.0134700888497, 0.0120244987091, 0.034759545895},
              {0.00576437084893, 0.0048156094702, 0.0208658145323},
              {0.353613161045, 0.30030658114, 1.63329606233}});
  check_case({"tum_fr2_desk_groundtruth.txt",
              "tum_fr2_desk_orbslam_estimate.txt",
              TrajectoryFormat::kTum,
              Alignment::kSim3,
              2174,
              {0.00612316303016, 0.00558619731871, 0.0214767855628},
              {0.00348501689089, 0.00303038299979, 0.0209077439409},
              {0.280519226267, 0.229556119581, 1.25940350271}});
}

TEST_CASE("trajectory files: a EuRoC ground truth against a TUM estimate gives evo's numbers",
          "[unit][metrics][realdata]") {
  check_case({"euroc_V1_02_groundtruth.csv",
              "euroc_V1_02_estimate_tum.txt",
              TrajectoryFormat::kEuroc,
              Alignment::kSE3,
              798,
              {0.0917271152069, 0.0815216219462, 0.255816733814},
              {0.0150767101596, 0.00610692246538, 0.217408924427},
              {0.357615594886, 0.0898756007484, 4.93915496025}});
}

TEST_CASE("trajectory files: KITTI 00 ORB-SLAM2 stereo gives evo's published APE", "[unit][metrics][realdata]") {
  check_case({"kitti_00_groundtruth_poses.txt",
              "kitti_00_orbslam_stereo_estimate.txt",
              TrajectoryFormat::kKitti,
              Alignment::kSE3,
              4541,
              {1.3034497145650266, 1.1569971285389768, 3.587949120678954},
              {0.0281203770174, 0.0193013109814, 0.302712490595},
              {0.114973520892, 0.0595834539859, 2.19661533731}});
}

TEST_CASE("trajectory files: EuRoC rows read in seconds with the quaternion w first", "[unit][metrics]") {
  test::TempDir dir;
  const auto path = dir / "data.csv";
  // A quarter turn about z (w = x = cos 45 deg would be about x; here w, z).
  test::write_text(path,
                   "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n"
                   "1403715524907143168,1,2,3,0.7071067811865476,0,0,0.7071067811865476,9,9\n"
                   "1403715525907143168,4,5,6,1,0,0,0\n");
  const PoseStream p = data::read_euroc_trajectory(path.string());
  REQUIRE(p.t.size() == 2);
  CHECK(p.t[1] - p.t[0] == Approx(1.0).margin(1e-6));
  CHECK(p.t[0] == Approx(1403715524.907143168).margin(1e-6));
  const Eigen::Matrix4d& a = p.world_from_cam[0];
  CHECK(a(0, 1) == Approx(-1).margin(1e-12));  // R e_y = -e_x: the turn is about z
  CHECK(a(1, 0) == Approx(1).margin(1e-12));
  CHECK(a(2, 2) == Approx(1).margin(1e-12));
  CHECK(a(0, 3) == 1);
  CHECK(a(2, 3) == 3);
}

TEST_CASE("trajectory files: malformed KITTI and EuRoC files and unequal lengths are refused by line",
          "[unit][metrics]") {
  using Catch::Contains;
  test::TempDir dir;
  const auto kitti = dir / "k.txt";
  test::write_text(kitti, "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n");
  CHECK_THROWS_AS(data::read_kitti_poses(kitti.string()), DataError);
  CHECK_THROWS_WITH(data::read_kitti_poses(kitti.string()), Contains("k.txt:2") && Contains("12 numbers"));
  test::write_text(kitti, "1 0 0 0 0 1 0 nan 0 0 1 0\n");
  CHECK_THROWS_WITH(data::read_kitti_poses(kitti.string()), Contains("k.txt:1") && Contains("non-finite"));
  const auto euroc = dir / "e.csv";
  test::write_text(euroc, "1000000000,0,0,0,1,0,0,0\n2000000000,0,0,0\n");
  CHECK_THROWS_WITH(data::read_euroc_trajectory(euroc.string()), Contains("e.csv") && Contains("2"));
  test::write_text(euroc, "2000000000,0,0,0,1,0,0,0\n1000000000,0,0,0,1,0,0,0\n");
  CHECK_THROWS_AS(data::read_euroc_trajectory(euroc.string()), DataError);
  const std::vector<Eigen::Matrix4d> three(3, Eigen::Matrix4d::Identity()), four(4, Eigen::Matrix4d::Identity());
  CHECK_THROWS_WITH(cam::compare_paired_trajectories(three, four, Alignment::kSE3, 1, false, "gt.txt", "est.txt"),
                    Contains("gt.txt has 3 poses and est.txt has 4"));
  CHECK_THROWS_AS(data::parse_trajectory_format("bag"), UsageError);
}

}  // namespace
}  // namespace egom2p
