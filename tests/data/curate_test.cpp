// Curation end to end on recordings written by the test and on the real files of realdata/.
#include "data/curate_run.h"
#include "framework/clips/clip_store.h"
#include "framework/config/config.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/dataset_adapter.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "framework/runtime/log.h"
#include "framework/util/geometry.h"
#include "models/modality_bases.h"
#include "tests/data/recording_fixture.h"

#include <ATen/ATen.h>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

using namespace egom2p;
using namespace egom2p::data;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// The four built-in plugins at their tiny defaults (64 x 64 video).
struct Plugins {
  std::vector<std::unique_ptr<Modality>> owned;
  std::map<std::string, const Modality*> map;
  Plugins() {
    for (const char* name : {"rgb", "depth", "gaze", "cam"}) {
      owned.push_back(ModalityRegistry::global().create(name));
      map[name] = owned.back().get();
    }
  }
  const Modality& operator[](const std::string& n) const { return *map.at(n); }
};

CurateSummary run(const fs::path& input, const fs::path& out, const std::string& adapter, CurateConfig c = {}) {
  c.adapter = adapter;
  c.input = input.string();
  c.dataset = "test";
  c.val_fraction = 0;
  CurateRunOptions o;
  o.out_root = out.string();
  o.workers = 2;
  o.progress = false;
  static const Plugins plugins;
  return curate_dataset(c, test::values_of(plugins.map), o);
}

// depth.mkv of the fixture's size at 30 FPS: `frames` frames in millimetres, frame i drawn by draw(i, mm).
void write_depth_video(const fs::path& recording, const test::FixtureRecording& fixture, int frames,
                       const std::function<void(int, cv::Mat&)>& draw) {
  VideoEncodeOptions o;
  o.codec = VideoEncodeOptions::Codec::kFfv1Gray16;
  o.fps = 30;
  VideoWriter depth((recording / "depth.mkv").string(), fixture.width, fixture.height, o);
  for (int i = 0; i < frames; ++i) {
    cv::Mat mm(fixture.height, fixture.width, CV_16UC1, cv::Scalar(0));
    draw(i, mm);
    depth.write(mm);
  }
  depth.finish();
}

std::string quiet_error(const CurateSummary& s) { return s.recordings.empty() ? "" : s.recordings[0].error; }

}  // namespace

TEST_CASE("a 5 s recording curates into standardized clips", "[unit][curate]") {
  test::TempDir dir;
  const test::FixtureRecording fixture;
  fixture.write(dir / "in" / "walk01");
  const CurateSummary s = run(dir / "in", dir / "clips", "generic");
  REQUIRE(s.failed == 0);
  CHECK(s.clips_written == 2);  // starts 0 s and 2 s; a third would end after 4.967 s
  const ClipStore store(dir / "clips");
  const auto ids = store.clip_ids("test", "train");
  REQUIRE(ids == std::vector<std::string>{"walk01_000000", "walk01_000001"});
  const Plugins plugins;

  for (int c = 0; c < 2; ++c) {
    const Clip clip = store.open("test", "train", ids[static_cast<size_t>(c)]);
    const double start = 2.0 * c;
    CHECK(clip.meta().source_start_s == Approx(start));
    CHECK(clip.meta().intrinsics->width == 64);
    // 128 x 96 -> 85 x 64 -> crop 10 px each side.
    CHECK(clip.meta().intrinsics->fx == Approx(100 * 85.0 / 128));
    CHECK(clip.meta().intrinsics->cx == Approx((63.5 + 0.5) * 85 / 128 - 0.5 - 10));

    // rgb: 16 frames, frame j is source frame round(30 (start + j / 8)).
    const ClipSignal rgb = plugins["rgb"].read(clip);
    REQUIRE(rgb.values.sizes() == at::IntArrayRef({16, 3, 64, 64}));
    const int64_t pairs[16] = {0, 4, 8, 11, 15, 19, 22, 26, 30, 34, 38, 41, 45, 49, 52, 56};
    for (int j = 0; j < 16; ++j) {
      const double red = (rgb.values[j][0].mean().item<double>() + 1) * 127.5;
      CHECK(red == Approx(40 + 60 * c + pairs[j]).margin(1.5));
    }

    // cam: 60 rows, row 0 identity, OpenCV axes, relative to the clip's first sample.
    const ClipSignal cam = plugins["cam"].read(clip);
    REQUIRE(cam.values.sizes() == at::IntArrayRef({60, 9}));
    const Eigen::Matrix4d flip = Eigen::Vector4d(1, -1, -1, 1).asDiagonal();
    const Eigen::Matrix4d first = test::FixtureRecording::gl_pose(start) * flip;
    for (int k = 0; k < 60; ++k) {
      geometry::Vector9d nine;
      for (int i = 0; i < 9; ++i) nine[i] = cam.values[k][i].item<double>();
      const Eigen::Matrix4d expected =
          geometry::invert_rigid(first) * test::FixtureRecording::gl_pose(start + k / 30.0) * flip;
      CHECK((geometry::pose_from_9d(nine) - expected).cwiseAbs().maxCoeff() < 1e-5);
    }
    CHECK((geometry::pose_from_9d(geometry::Vector9d(cam.values[0].to(at::kDouble).data_ptr<double>())) -
           Eigen::Matrix4d::Identity())
              .norm() < 1e-6);
    // Forward in OpenCV is +z: walking along OpenGL -z shows as +z motion in the first camera's frame.
    CHECK(cam.values[59][8].item<double>() > 1.0);

    // gaze: where the rays hit the 64 x 64 image; outside the crop: kept, marked invalid.
    const ClipSignal gaze = plugins["gaze"].read(clip);
    int valid = 0;
    for (int k = 0; k < 60; ++k) {
      const Eigen::Vector2d px = fixture.gaze_pixel(start + k / 30.0);
      const double x = ((px.x() + 0.5) * 85 / 128 - 10) / 64, y = (px.y() + 0.5) * 64 / 96 / 64;
      const bool inside = x >= 0 && x <= 1 && y >= 0 && y <= 1;
      CHECK(gaze.valid[k].item<bool>() == inside);
      if (inside) {
        ++valid;
        CHECK(gaze.values[k][0].item<double>() == Approx(x).margin(1e-5));
        CHECK(gaze.values[k][1].item<double>() == Approx(y).margin(1e-5));
      }
    }
    CHECK(valid > 20);
  }
  const std::string summary = test::read_text(s.summary_path);
  CHECK_THAT(summary, Contains("clips_written: 2") && Contains("rgb: 2") && Contains("cam: 2"));

  // Resumable: a second run writes nothing new; a deleted clip is written again.
  CHECK(run(dir / "in", dir / "clips", "generic").clips_existing == 2);
  fs::remove_all(store.clip_dir("test", "train", ids[1]));
  const CurateSummary again = run(dir / "in", dir / "clips", "generic");
  CHECK(again.clips_written == 1);
  CHECK(again.clips_existing == 1);
}

TEST_CASE("generic frames + depth PNGs with jittered times: nearest frames, metric inverse depth", "[unit][curate]") {
  test::TempDir dir;
  const fs::path rec = dir / "in" / "desk";
  fs::create_directories(rec / "rgb");
  fs::create_directories(rec / "depth");
  test::write_text(rec / "recording.yaml",
                   "intrinsics: {fx: 80, fy: 80, cx: 39.5, cy: 29.5, width: 80, height: 60}\ndepth_scale: 1000\n");
  std::string rgb_times, depth_times;
  std::vector<double> times;
  for (int i = 0; i < 66; ++i) {  // 2.2 s at ~30 FPS with +-4 ms jitter (a variable frame rate)
    const double t = i / 30.0 + ((i * 7) % 5 - 2) * 0.002;
    times.push_back(t);
    cv::imwrite((rec / "rgb" / fmt::format("{:06d}.png", i)).string(),
                cv::Mat(60, 80, CV_8UC3, cv::Scalar(90, 128, 40 + 2 * i)));
    cv::Mat d(60, 80, CV_16U);
    for (int x = 0; x < 80; ++x) d.col(x).setTo(1000 + 25 * x);  // 1.0 .. 2.975 m, left to right
    d(cv::Rect(0, 0, 80, 4)) = 0;                                // invalid rows at the top
    cv::imwrite((rec / "depth" / fmt::format("{:06d}.png", i)).string(), d);
    rgb_times += fmt::format("{}\n", t);
    depth_times += fmt::format("{}\n", t + 0.001);
  }
  test::write_text(rec / "rgb_times.txt", rgb_times);
  test::write_text(rec / "depth_times.txt", depth_times);
  const CurateSummary s = run(dir / "in", dir / "clips", "generic");
  REQUIRE(s.failed == 0);
  REQUIRE(s.clips_written == 1);
  const Clip clip = ClipStore(dir / "clips").open("test", "train", "desk_000000");
  const Plugins plugins;
  const ClipSignal rgb = plugins["rgb"].read(clip);
  for (int j = 0; j < 16; ++j) {  // the frame nearest j / 8 under the jitter; red carries 2 i
    int nearest = 0;
    for (int i = 0; i < 66; ++i)
      if (std::abs(times[i] - j / 8.0) < std::abs(times[nearest] - j / 8.0)) nearest = i;
    CHECK((rgb.values[j][0].mean().item<double>() + 1) * 127.5 == Approx(40 + 2 * nearest).margin(1.5));
  }
  // 80 x 60 -> 85 x 64 -> crop 10 px: the clip sees columns ~9.4 .. 69.6 of the source.
  const auto& range = clip.meta().params.at("depth");
  CHECK(1 / range.at("inv_max") == Approx(1.0 + 0.025 * 10).margin(0.03));
  CHECK(1 / range.at("inv_min") == Approx(1.0 + 0.025 * 69).margin(0.03));
  const ClipSignal depth = plugins["depth"].read(clip);
  CHECK_FALSE(depth.valid[0][0][0][32].item<bool>());  // the invalid top rows stay invalid
  CHECK(depth.valid[0][0][40][32].item<bool>());
  // Left is nearer: larger inverse depth, so a larger normalized value.
  CHECK(depth.values[5][0][40][2].item<double>() > depth.values[5][0][40][60].item<double>());
  CHECK(depth.values[5][0][40][0].item<double>() == Approx(1.0).margin(1e-4));
}

namespace {
// A stream plugin of `channels` values, as an out-of-tree one derives it.
class ValuesModality final : public models::SequenceModalityBase {
 public:
  explicit ValuesModality(int64_t channels) : SequenceModalityBase(channels) { set_profile(Profile::kTiny); }
  std::string name() const override { return "vals"; }
};
}  // namespace

TEST_CASE("a plugin's value stream <name>.csv of the generic layout curates into its clips", "[unit][curate]") {
  test::TempDir dir;
  const fs::path rec = dir / "in" / "walk";
  fs::create_directories(rec);
  test::write_text(rec / "recording.yaml", "depth_scale: 1000\n");
  // a = 1 + 2 t, b = 3 - t, c = t^2 at 50 Hz over 6 s, with no samples in (3.0, 3.5).
  std::string csv = "t,a,b,c\n";
  for (int i = 0; i <= 300; ++i) {
    const double t = i / 50.0;
    if (t > 3.0 + 1e-9 && t < 3.5 - 1e-9) continue;
    csv += fmt::format("{},{},{},{}\n", t, 1 + 2 * t, 3 - t, t * t);
  }
  test::write_text(rec / "vals.csv", csv);
  const ValuesModality vals(3);
  CurateConfig c;
  c.input = (dir / "in").string();
  c.dataset = "walks";
  c.val_fraction = 0;
  CurateRunOptions o;
  o.out_root = (dir / "clips").string();
  o.progress = false;
  const CurateSummary s = curate_dataset(c, {&vals}, o);
  REQUIRE(s.recordings.size() == 1);
  const RecordingReport& r = s.recordings[0];
  INFO(r.error);
  // Clips at 0, 2 and 4 s; the one at 2 s spans the 0.5 s hole (more than max_gap_s 0.2): left out.
  CHECK(r.clips_written == 2);
  CHECK(r.windows_empty == 1);
  CHECK(r.modalities_dropped.at("vals") == 1);
  REQUIRE_FALSE(r.notes.empty());
  CHECK_THAT(r.notes[0], Contains("walk_000001: vals dropped: no valid sample near t = 3.0"));
  const Clip clip = ClipStore(dir / "clips").open("walks", "train", "walk_000002");
  const ClipSignal signal = vals.read(clip);
  REQUIRE(signal.values.sizes() == at::IntArrayRef({60, 3}));
  for (int k : {0, 1, 17, 59}) {  // t = 4 + k / 30: a and b linear, exact; c linear between 50 Hz samples
    const double t = 4 + k / 30.0;
    CHECK(signal.values[k][0].item<double>() == Approx(1 + 2 * t).epsilon(1e-6));
    CHECK(signal.values[k][1].item<double>() == Approx(3 - t).epsilon(1e-6));
    CHECK(signal.values[k][2].item<double>() == Approx(t * t).margin(0.02 * 0.02 / 4 + 1e-6));
  }
  CHECK(clip.meta().duration_s == 2.0);
  CHECK_FALSE(clip.meta().intrinsics);  // no video: no camera

  // A plugin of another channel count refuses the stream, naming its columns.
  const ValuesModality four(4);
  c.dataset = "four";
  const CurateSummary bad = curate_dataset(c, {&four}, o);
  CHECK_THAT(bad.recordings.at(0).error, Contains("stream 'vals' has 3 channels (a, b, c), the vals modality reads 4"));
  // A recording none of whose streams is curated.
  fs::remove(rec / "vals.csv");
  test::write_text(rec / "other.csv", "t,x\n0,1\n");
  c.dataset = "none";
  const CurateSummary none = curate_dataset(c, {&vals}, o);
  CHECK_THAT(none.recordings.at(0).error,
             Contains("none of its streams (other) is one the configured modalities (vals) curate"));
  // A stream file of times only.
  test::write_text(rec / "vals.csv", "t\n0\n0.02\n");
  c.dataset = "times";
  const CurateSummary times = curate_dataset(c, {&vals}, o);
  CHECK_THAT(times.recordings.at(0).error, Contains("vals.csv: no value columns besides t"));
}

TEST_CASE("clips are split by recording, never one recording in two splits", "[unit][curate]") {
  CurateConfig c;
  c.val_fraction = 0.3;
  c.test_fraction = 0.2;
  c.val_recordings = {"rec_pinned"};
  c.test_recordings = {"rec17"};
  std::vector<std::string> ids{"rec_pinned"};
  for (int i = 0; i < 399; ++i) ids.push_back("rec" + std::to_string(i));
  const std::vector<std::string> splits = assign_splits(ids, c, 7);
  CHECK(splits == assign_splits(ids, c, 7));  // deterministic
  std::map<std::string, int> counts;
  for (const std::string& s : splits) ++counts[s];
  CHECK(counts["val"] == 120);  // exactly the fractions, the pinned recording included
  CHECK(counts["test"] == 80);
  CHECK(splits[0] == "val");
  CHECK(splits[18] == "test");  // rec17, pinned to test
  // The order of the ids does not matter; another seed gives another split.
  std::vector<std::string> reversed(ids.rbegin(), ids.rend());
  std::vector<std::string> back = assign_splits(reversed, c, 7);
  std::reverse(back.begin(), back.end());
  CHECK(back == splits);
  CHECK(assign_splits(ids, c, 8) != splits);
  // Small datasets get their share too: 8 recordings at 0.15 -> 1 val; 1 recording -> train.
  CurateConfig small;
  small.val_fraction = 0.15;
  const auto eight = assign_splits({"a", "b", "c", "d", "e", "f", "g", "h"}, small, 0);
  CHECK(std::count(eight.begin(), eight.end(), "val") == 1);
  CHECK(assign_splits({"solo"}, small, 0) == std::vector<std::string>{"train"});

  test::TempDir dir;
  test::FixtureRecording fixture;
  fixture.seconds = 2.5;
  fixture.write(dir / "in" / "solo");
  CHECK(run(dir / "in", dir / "clips", "generic").clips_written == 1);
  CurateConfig moved;
  moved.val_recordings = {"solo"};
  const CurateSummary s = run(dir / "in", dir / "clips", "generic", moved);
  CHECK(s.failed == 1);
  CHECK_THAT(quiet_error(s), Contains("two splits"));
}

TEST_CASE("bad recordings are reported with their message and skipped", "[unit][curate]") {
  test::TempDir dir;
  const fs::path in = dir / "in";
  auto expect_failure = [&](const std::string& name, const std::string& message) {
    const CurateSummary s = run(in / name, dir / ("clips_" + name), "generic");
    REQUIRE(s.recordings.size() == 1);
    CHECK(s.failed == 1);
    CHECK_THAT(s.recordings[0].error, Contains(message));
    CHECK_THAT(test::read_text(s.summary_path), Contains("recordings_failed: 1"));
  };
  test::FixtureRecording base;
  base.seconds = 2.5;
  base.with_video = false;

  SECTION("CSV with a missing column") {
    base.write(in / "r");
    std::string t = test::read_text(in / "r" / "trajectory.csv");
    t.replace(0, t.find('\n'), "t,tx,ty,tz,qx,qy,qz,qq");
    test::write_text(in / "r" / "trajectory.csv", t);
    expect_failure("r", "missing column 'qw'");
  }
  SECTION("an empty CSV") {
    base.write(in / "r");
    test::write_text(in / "r" / "trajectory.csv", "");
    expect_failure("r", "trajectory.csv: empty file");
  }
  SECTION("non-monotonic timestamps") {
    base.write(in / "r");
    std::string g = test::read_text(in / "r" / "gaze.csv");
    g += "0.5,0,0,1,1\n";
    test::write_text(in / "r" / "gaze.csv", g);
    expect_failure("r", "not increasing");
  }
  SECTION("NaN in a pose") {
    base.write(in / "r");
    std::string t = test::read_text(in / "r" / "trajectory.csv");
    const size_t line3 = t.find('\n', t.find('\n', t.find('\n') + 1) + 1) + 1;
    const size_t cell = t.find(',', line3) + 1;  // tx of the third pose (file line 4)
    t.replace(cell, t.find(',', cell) - cell, "nan");
    test::write_text(in / "r" / "trajectory.csv", t);
    expect_failure("r", "trajectory.csv:4: pose has a non-finite value");
  }
  SECTION("intrinsics missing") {
    base.with_video = true;
    base.with_intrinsics = false;
    base.write(in / "r");
    expect_failure("r", "intrinsics missing");
  }
  SECTION("depth PNG of the wrong bit depth") {
    base.write(in / "r");
    fs::create_directories(in / "r" / "depth");
    std::string times;
    for (int i = 0; i < 75; ++i) {
      cv::imwrite((in / "r" / "depth" / fmt::format("{:06d}.png", i)).string(),
                  cv::Mat(96, 128, CV_8U, cv::Scalar(100)));
      times += fmt::format("{}\n", i / 30.0);
    }
    test::write_text(in / "r" / "rgb_times.txt", times);
    test::write_text(in / "r" / "depth_times.txt", times);
    expect_failure("r", "16-bit");
  }
  SECTION("a recording shorter than one clip") {
    base.seconds = 1.5;
    base.write(in / "r");
    expect_failure("r", "shorter than one clip");
  }
  SECTION("a truncated video") {
    base.with_video = true;
    base.write(in / "r");
    fs::resize_file(in / "r" / "video.mp4", fs::file_size(in / "r" / "video.mp4") / 3);
    expect_failure("r", "video.mp4");
  }
  SECTION("the real tree.avi: its header says 444 frames, 68 decode, far too sparse for 8 FPS") {
    const std::string tree = test::realdata("video/opencv_samples_tree.avi");
    if (tree.empty()) return;
    fs::create_directories(in / "tree");
    test::write_text(in / "tree" / "recording.yaml",
                     "intrinsics: {fx: 300, fy: 300, cx: 159.5, cy: 119.5, width: 320, height: 240}\n");
    fs::create_symlink(tree, in / "tree" / "video.avi");
    std::vector<std::string> warnings;
    log::set_sink([&](log::Level level, std::string_view line) {
      if (level == log::Level::kWarn) warnings.emplace_back(line);
    });
    expect_failure("tree", "too sparse");
    log::set_sink(nullptr);
    bool header_warned = false;
    for (const auto& w : warnings) header_warned |= w.find("header says 444 frames, 68 decode") != std::string::npos;
    CHECK(header_warned);
  }
  SECTION("fail-fast stops and rethrows") {
    base.seconds = 1.0;
    base.write(in / "a");
    base.write(in / "b");
    CurateConfig c;
    c.adapter = "generic";
    c.input = in.string();
    c.dataset = "test";
    CurateRunOptions o;
    o.out_root = (dir / "ff").string();
    o.fail_fast = true;
    o.progress = false;
    const Plugins plugins;
    CHECK_THROWS_WITH(curate_dataset(c, test::values_of(plugins.map), o), Contains("shorter than one clip"));
  }
}

TEST_CASE("generic layout: a video's time offset moves its frames on the recording's clock", "[unit][curate]") {
  test::TempDir dir;
  test::FixtureRecording fixture;
  fixture.seconds = 3.5;
  fixture.with_gaze = false;
  fixture.write(dir / "in" / "late");
  // The video starts 1 s into the recording: the streams share 1.0 .. 3.47 s, one clip at 1.0.
  test::write_text(dir / "in" / "late" / "recording.yaml",
                   test::read_text(dir / "in" / "late" / "recording.yaml") + "video_time_offset: 1.0\n");
  const CurateSummary s = run(dir / "in", dir / "clips", "generic");
  REQUIRE(s.clips_written == 1);
  const Clip clip = ClipStore(dir / "clips").open("test", "train", "late_000000");
  CHECK(clip.meta().source_start_s == Approx(1.0));
  const ClipSignal rgb = ModalityRegistry::global().create("rgb")->read(clip);
  // Clip frame j is the video's frame at j / 8 s after its own start: red 40 + round(30 j / 8).
  for (int j : {0, 5, 15})
    CHECK((rgb.values[j][0].mean().item<double>() + 1) * 127.5 == Approx(40 + std::round(30.0 * j / 8)).margin(1.5));
}

TEST_CASE("generic layout: depth_time_offset moves the depth frames on the recording's clock", "[unit][curate]") {
  test::TempDir dir;
  test::FixtureRecording fixture;
  fixture.seconds = 3.5;
  fixture.with_gaze = false;
  const fs::path rec = dir / "in" / "late";
  fixture.write(rec);
  // depth.mkv starts 1 s into the recording; its frame i is a wall at 1 + 0.02 i m.
  write_depth_video(rec, fixture, 105, [](int i, cv::Mat& mm) { mm.setTo(1000 + 20 * i); });
  test::write_text(rec / "recording.yaml", test::read_text(rec / "recording.yaml") + "depth_time_offset: 1.0\n");
  // The streams share 1.0 .. 3.47 s: one clip at 1.0.
  const CurateSummary s = run(dir / "in", dir / "clips", "generic");
  REQUIRE(s.clips_written == 1);
  const Clip clip = ClipStore(dir / "clips").open("test", "train", "late_000000");
  CHECK(clip.meta().source_start_s == Approx(1.0));
  const ClipSignal d = ModalityRegistry::global().create("depth")->read(clip);
  const double lo = clip.meta().param("depth", "inv_min", "test"), hi = clip.meta().param("depth", "inv_max", "test");
  // Clip frame j is at 1 + j / 8 s: depth frame round(30 j / 8) of the file.
  for (int j : {0, 4, 12}) {
    const double inverse = (d.values[j].mean().item<double>() + 1) * 0.5 * (hi - lo) + lo;
    CHECK(1 / inverse == Approx(1 + 0.02 * std::round(30.0 * j / 8)).margin(0.01));
  }
}

TEST_CASE("depth curation: depth_filter's inpaint_radius, bilateral_diameter and bilateral_sigma_px reach noisy depth",
          "[unit][curate]") {
  test::TempDir dir;
  test::FixtureRecording fixture;
  fixture.seconds = 2.2;
  fixture.with_gaze = false;
  fixture.with_video = false;  // depth is the camera
  const fs::path rec = dir / "in" / "kinect";
  fixture.write(rec);
  // A noisy wall at 1.5 m with a few small holes, as a Kinect records it.
  cv::RNG rng(7);
  write_depth_video(rec, fixture, fixture.frames(), [&](int, cv::Mat& mm) {
    rng.fill(mm, cv::RNG::NORMAL, 1500, 20);
    for (int k = 0; k < 12; ++k) cv::circle(mm, {rng.uniform(20, 108), rng.uniform(20, 76)}, 5, 0, -1);
  });
  test::write_text(rec / "recording.yaml", test::read_text(rec / "recording.yaml") + "noisy_depth: true\n");
  const auto curated_depth = [&](const std::string& name, const std::vector<std::string>& overrides) {
    const Config config = load_config("", overrides);
    CurateConfig c;
    c.adapter = "generic";
    c.input = (dir / "in").string();
    c.dataset = "test";
    c.val_fraction = 0;
    CurateRunOptions run_options;
    run_options.out_root = (dir / name).string();
    run_options.progress = false;
    const CurateSummary s = curate_dataset(c, {&config.modality("depth"), &config.modality("cam")}, run_options);
    REQUIRE(s.clips_written == 1);
    const Clip clip = ClipStore(dir / name).open("test", "train", "kinect_000000");
    return config.modality("depth").read(clip).values;
  };
  const std::string key = "modalities.depth.curate.depth_filter.";
  const at::Tensor base = curated_depth("base", {});
  for (const char* setting : {"inpaint_radius=1", "bilateral_diameter=1", "bilateral_sigma_px=0.2"}) {
    INFO(setting);
    CHECK_FALSE(curated_depth(setting, {key + setting}).equal(base));
  }
  CHECK_THROWS_WITH(load_config("", {key + "bilateral_diameter=16"}), Contains("bilateral_diameter"));
}

TEST_CASE("generic layout: gaze rays in another camera convention (ray_axes) project as in OpenCV", "[unit][curate]") {
  test::TempDir dir;
  test::FixtureRecording fixture;  // 128 x 96, fx = fy = 100, cx = 63.5, cy = 47.5
  fixture.seconds = 1;
  fixture.with_gaze = false;
  fixture.write(dir / "rec");
  test::write_text(dir / "rec" / "recording.yaml",
                   test::read_text(dir / "rec" / "recording.yaml") + "gaze: {ray_axes: RUB}\n");
  // RUB: x right, y up, z backward. Forward is -z; up is +y, so up in the image (smaller v).
  test::write_text(dir / "rec" / "gaze.csv", "t,dx,dy,dz\n0,0,0,-1\n0.1,0.2,0,-1\n0.2,0,0.1,-1\n0.3,0,0,1\n");
  const Recording rec = DatasetAdapterRegistry::global().create("generic")->read((dir / "rec").string());
  const PointStream* g = rec.find<PointStream>("gaze", "test");
  REQUIRE(g);
  REQUIRE(g->point.size() == 4);
  CHECK(g->point[0].x() == Approx(64.0 / 128));  // the principal point's pixel centre
  CHECK(g->point[0].y() == Approx(48.0 / 96));
  CHECK(g->point[1].x() == Approx((63.5 + 20 + 0.5) / 128));
  CHECK(g->point[2].y() == Approx((47.5 - 10 + 0.5) / 96));
  CHECK(g->valid == std::vector<bool>{true, true, true, false});  // +z in RUB points backward
}
