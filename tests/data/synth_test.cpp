// The synthetic generator: geometry consistency on curated clips, gaze on the fixated objects,
// determinism and variation.
#include "data/synth/synth.h"
#include "data/curate_run.h"
#include "data/depth_codec.h"
#include "data/synth/render.h"
#include "data/synth/synth_bench.h"
#include "data/video_io.h"
#include "framework/clips/clip_store.h"
#include "framework/config/config_node.h"
#include "framework/config/config_reader.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/dataset_adapter.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "framework/runtime/log.h"
#include "framework/util/geometry.h"
#include "tests/test_support.h"

#include <ATen/ATen.h>
#include <opencv2/core.hpp>

#include <fstream>

using namespace egom2p;
using namespace egom2p::data;
namespace fs = std::filesystem;

namespace {

synth::SynthConfig small_config() {
  synth::SynthConfig c;
  c.full = {1, 4.5};
  c.nogaze.recordings = 0;
  c.nodepth.recordings = 0;
  c.noisy.recordings = 0;
  return c;
}

// small_config() at a size that renders in a blink: one recording of 2 s at 32 x 24.
synth::SynthConfig tiny_render_config() {
  synth::SynthConfig c = small_config();
  c.full.seconds = 2;
  c.width = 32;
  c.height = 24;
  return c;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_CASE("synth: depth of frame i reprojected with the poses matches frame j's depth", "[unit][synth]") {
  test::TempDir dir;
  const synth::SynthConfig config = small_config();
  const auto jobs = synth::plan_jobs(config, 3);
  REQUIRE(jobs.size() == 1);
  synth::write_recording(jobs[0], config, (dir / "rec").string());

  std::vector<std::unique_ptr<Modality>> owned;
  std::map<std::string, const Modality*> plugins;
  for (const char* m : {"rgb", "depth", "gaze", "cam"}) {
    owned.push_back(ModalityRegistry::global().create(m));
    plugins[m] = owned.back().get();
  }
  CurateConfig cc;
  cc.input = (dir / "rec").string();
  cc.input_holds_datasets = true;
  cc.val_fraction = 0;
  CurateRunOptions ro;
  ro.out_root = (dir / "clips").string();
  ro.progress = false;
  const auto summaries = curate_all(cc, test::values_of(plugins), ro);
  REQUIRE(summaries.size() == 1);
  REQUIRE(summaries[0].clips_written == 2);

  const ClipStore store(dir / "clips");
  for (const std::string& id : store.clip_ids("synth_full", "train")) {
    const Clip clip = store.open("synth_full", "train", id);
    for (const char* m : {"rgb", "depth", "gaze", "cam"}) REQUIRE(clip.has(m));
    const ClipSignal depth = plugins["depth"]->read(clip);
    const ClipSignal cam = plugins["cam"]->read(clip);  // checks rotations and row 0 = identity
    const PinholeIntrinsics k = *clip.meta().intrinsics;
    const data::DepthNormalization range{clip.meta().params.at("depth").at("inv_min"),
                                         clip.meta().params.at("depth").at("inv_max")};
    auto metres = [&](int frame, int v, int u) {
      if (!depth.valid[frame][0][v][u].item<bool>()) return 0.0;
      const double x = depth.values[frame][0][v][u].item<double>();
      return 1.0 / (range.inv_min + (x + 1) / 2 * (range.inv_max - range.inv_min));
    };
    auto pose = [&](int sample) {
      geometry::Vector9d nine;
      for (int c = 0; c < 9; ++c) nine[c] = cam.values[sample][c].item<double>();
      return geometry::pose_from_9d(nine);
    };
    const int pairs[16] = {0, 4, 8, 11, 15, 19, 22, 26, 30, 34, 38, 41, 45, 49, 52, 56};
    int checked = 0, agree = 0;
    for (int i = 0; i + 1 < 16; i += 3) {
      const int j = i + 1;
      const Eigen::Matrix4d j_from_i = geometry::invert_rigid(pose(pairs[j])) * pose(pairs[i]);
      for (int v = 0; v < 64; v += 2)
        for (int u = 0; u < 64; u += 2) {
          const double z = metres(i, v, u);
          if (z <= 0) continue;
          const Eigen::Vector3d p_i((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
          const Eigen::Vector3d p_j = (j_from_i * p_i.homogeneous()).head<3>();
          if (p_j.z() <= 0.1) continue;
          const int uj = static_cast<int>(std::lround(k.fx * p_j.x() / p_j.z() + k.cx));
          const int vj = static_cast<int>(std::lround(k.fy * p_j.y() / p_j.z() + k.cy));
          if (uj < 0 || uj >= 64 || vj < 0 || vj >= 64) continue;
          const double zj = metres(j, vj, uj);
          if (zj <= 0) continue;
          ++checked;
          if (std::abs(zj - p_j.z()) < 0.05 * p_j.z()) ++agree;
        }
    }
    INFO(id << ": " << agree << " of " << checked << " reprojected pixels agree");
    REQUIRE(checked > 1000);
    CHECK(agree > 0.9 * checked);
  }
}

TEST_CASE("synth: valid gaze lands on the fixated object, through gaze.csv and the adapter", "[unit][synth]") {
  test::TempDir dir;
  const synth::SynthConfig config = small_config();
  const synth::Job job = synth::plan_jobs(config, 11).at(0);
  synth::write_recording(job, config, dir.path().string());
  const Recording rec = DatasetAdapterRegistry::global().create("generic")->read((dir / job.dataset / job.id).string());
  REQUIRE(rec.has("gaze"));
  const synth::Scene scene = synth::scene_of(job);
  const synth::Motion motion = synth::motion_of(job, scene, config);
  const PinholeIntrinsics k = synth::intrinsics_of(config);
  REQUIRE(rec.find<PointStream>("gaze", "test")->t.size() == motion.gaze.size());
  int fixations = 0, on_target = 0, invalid = 0;
  for (size_t i = 0; i < motion.gaze.size(); i += 2) {
    const synth::GazeSample& g = motion.gaze[i];
    if (!rec.find<PointStream>("gaze", "test")->valid[i]) ++invalid;
    if (!g.valid || g.object < 0 || g.saccade || !rec.find<PointStream>("gaze", "test")->valid[i]) continue;
    const synth::Frame f = synth::render(scene, motion.world_from_cam[i], k);
    const int u = static_cast<int>(rec.find<PointStream>("gaze", "test")->point[i].x() * k.width - 0.5 + 0.5);
    const int v = static_cast<int>(rec.find<PointStream>("gaze", "test")->point[i].y() * k.height - 0.5 + 0.5);
    ++fixations;
    if (u >= 0 && u < k.width && v >= 0 && v < k.height && f.object.at<int32_t>(v, u) == g.object) ++on_target;
  }
  INFO(on_target << " of " << fixations << " fixation samples on target, " << invalid << " invalid");
  REQUIRE(fixations > 20);
  CHECK(on_target > 0.9 * fixations);
  CHECK(invalid > 0);  // blinks
  // Poses are rotations.
  for (const auto& p : motion.world_from_cam) CHECK(std::abs(p.topLeftCorner<3, 3>().determinant() - 1) < 1e-9);
}

TEST_CASE("synth: same seed, same bytes, other seeds, other scenes", "[unit][synth]") {
  test::TempDir dir;
  synth::SynthConfig config = small_config();
  config.full.seconds = 2.5;
  const synth::Job a = synth::plan_jobs(config, 5).at(0);
  synth::write_recording(a, config, (dir / "one").string());
  synth::write_recording(a, config, (dir / "two").string());
  for (const char* f : {"video.mp4", "depth.mkv", "trajectory.csv", "gaze.csv", "recording.yaml", "synth.yaml"}) {
    INFO(f);
    const std::string x = bytes(dir / "one" / a.dataset / a.id / f);
    CHECK(!x.empty());
    CHECK(x == bytes(dir / "two" / a.dataset / a.id / f));
  }
  const synth::Job b = synth::plan_jobs(config, 6).at(0);
  CHECK(a.seed != b.seed);
  const synth::Scene sa = synth::scene_of(a), sb = synth::scene_of(b);
  CHECK((sa.size - sb.size).norm() > 1e-3);
  const PinholeIntrinsics k = synth::intrinsics_of(config);
  const synth::Frame fa = synth::render(sa, synth::motion_of(a, sa, config).world_from_cam[0], k);
  const synth::Frame fb = synth::render(sb, synth::motion_of(b, sb, config).world_from_cam[0], k);
  CHECK(cv::norm(fa.rgb, fb.rgb, cv::NORM_L1) > 1000);
  // Variants: recordings per variant and which streams each has.
  synth::SynthConfig all;
  const auto jobs = synth::plan_jobs(all, 0);
  std::map<std::string, int> per;
  for (const auto& j : jobs) ++per[j.dataset];
  CHECK(per["synth_full"] == 8);
  CHECK(per["synth_nogaze"] == 4);
  CHECK(per["synth_noisy"] == 3);
  CHECK_FALSE(all.nogaze.gaze);
  CHECK_FALSE(all.nodepth.depth);
  CHECK(all.noisy.noisy_depth);
}

TEST_CASE("synth: salient_scale scales the salient objects and nothing else of the scene", "[unit][synth]") {
  synth::SynthConfig config = small_config();
  const synth::Job one = synth::plan_jobs(config, 5).at(0);
  config.salient_scale = 2.5;
  const synth::Job big = synth::plan_jobs(config, 5).at(0);
  CHECK(big.salient_scale == 2.5);
  const synth::Scene a = synth::scene_of(one), b = synth::scene_of(big);
  REQUIRE(a.objects.size() == b.objects.size());
  REQUIRE(!a.salient_objects().empty());
  for (size_t i = 0; i < a.objects.size(); ++i) {
    INFO("object " << i << " " << a.objects[i].name);
    const float scale = a.objects[i].salient ? 2.5f : 1.0f;
    CHECK((b.objects[i].half - scale * a.objects[i].half).norm() < 1e-5f);
  }
  synth::SynthConfig bad;
  try {
    ConfigReader::read(parse_config_text("salient_scale: 0\n", "s.yaml"), bad);
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith("s.yaml:1:16: salient_scale"));
  }
}

TEST_CASE("synth: the noisy variant has Kinect-like holes that curation fills", "[unit][synth]") {
  test::TempDir dir;
  synth::SynthConfig config = small_config();
  config.full.recordings = 0;
  config.noisy = {1, 2.5, true, true, false, true, true};
  const synth::Job job = synth::plan_jobs(config, 2).at(0);
  synth::write_recording(job, config, dir.path().string());
  const Recording rec = DatasetAdapterRegistry::global().create("generic")->read((dir / job.dataset / job.id).string());
  CHECK(rec.find<FrameStream>("depth", "test")->noisy);
  std::vector<std::unique_ptr<Modality>> owned;
  std::map<std::string, const Modality*> plugins;
  for (const char* m : {"rgb", "depth", "cam"}) {
    owned.push_back(ModalityRegistry::global().create(m));
    plugins[m] = owned.back().get();
  }
  const RecordingReport r =
      curate_recording(rec, (dir / "clips").string(), "train", CurateConfig{}, test::values_of(plugins));
  REQUIRE(r.clips_written == 1);
  const Clip clip = ClipStore(dir / "clips").open("dataset", "train", r.recording + "_000000");
  const ClipSignal depth = plugins["depth"]->read(clip);
  // The raw frames' holes (speckle, edges, blobs, out of range) against the curated clip's:
  // closing + inpainting fill the small ones; beyond-range regions stay invalid.
  double raw_invalid = 0;
  const auto raw = read_video((dir / job.dataset / job.id / "depth.mkv").string(), PixelLayout::kGray16);
  for (int j = 0; j < 16; ++j) {
    const cv::Mat crop = raw[static_cast<size_t>(std::lround(3.75 * j))].image(cv::Rect(8, 0, 64, 64));
    raw_invalid += 1.0 - cv::countNonZero(crop) / 4096.0;
  }
  raw_invalid /= 16;
  const double invalid = 1 - depth.valid.to(at::kFloat).mean().item<double>();
  INFO("invalid: raw " << raw_invalid << ", curated " << invalid);
  CHECK(raw_invalid > 0.02);
  CHECK(invalid < 0.8 * raw_invalid);
}

TEST_CASE("synth: resume keeps a recording only if the config renders the same one", "[unit][synth]") {
  test::TempDir dir;
  synth::SynthConfig config = tiny_render_config();
  const std::string out = (dir / "rec").string();
  const fs::path video = dir / "rec" / "synth_full" / "rec0000" / "video.mp4";
  CHECK(synth::synthesize(config, 3, out, 1, false).recordings_written == 1);
  const auto first_write = fs::last_write_time(video);
  const synth::SynthSummary again = synth::synthesize(config, 3, out, 1, false);
  CHECK(again.recordings_existing == 1);
  CHECK(again.recordings_written == 0);
  CHECK(fs::last_write_time(video) == first_write);

  // Another object size into the same folder: refused before anything is rendered, naming the key.
  config.salient_scale = 2.5;
  try {
    synth::synthesize(config, 3, out, 1, false);
    FAIL("no error");
  } catch (const UsageError& e) {
    CHECK_THAT(e.what(), Catch::Contains("synth_full/rec0000/synth.yaml"));
    CHECK_THAT(e.what(), Catch::Contains("salient_scale 1, the config asks for 2.5"));
  }
  CHECK(fs::last_write_time(video) == first_write);
  // So is another seed (the recording's seed is one of its settings).
  config.salient_scale = 1;
  CHECK_THROWS_AS(synth::synthesize(config, 4, out, 1, false), UsageError);
  // resume: false renders it again, and then it matches.
  config.salient_scale = 2.5;
  config.resume = false;
  CHECK(synth::synthesize(config, 3, out, 1, false).recordings_written == 1);
  config.resume = true;
  CHECK(synth::synthesize(config, 3, out, 1, false).recordings_existing == 1);

  // A recording from before settings were recorded is kept, not compared.
  const fs::path meta = dir / "rec" / "synth_full" / "rec0000" / "synth.yaml";
  std::string text = bytes(meta);
  const size_t at = text.find("settings: ");
  REQUIRE(at != std::string::npos);
  text.erase(at, text.find('\n', at) + 1 - at);
  std::ofstream(meta, std::ios::binary) << text;
  config.salient_scale = 1;
  std::vector<std::string> warnings;
  log::set_sink([&](log::Level level, std::string_view line) {
    if (level == log::Level::kWarn) warnings.emplace_back(line);
  });
  const synth::SynthSummary old_one = synth::synthesize(config, 3, out, 1, false);
  // A config that no longer plans rec0000: it stays, with a warning, since curation would read it.
  config.full.recordings = 0;
  config.noisy = {1, 2};
  const synth::SynthSummary other = synth::synthesize(config, 3, out, 1, false);
  log::set_sink(nullptr);
  CHECK(old_one.recordings_existing == 1);
  CHECK(other.recordings_written == 1);
  CHECK(fs::exists(video));
  REQUIRE(warnings.size() == 2);
  CHECK_THAT(warnings[0], Catch::Contains("kept 1 finished recordings") && Catch::Contains("not compared"));
  CHECK_THAT(warnings[1], Catch::Contains("1 recordings in") && Catch::Contains("synth_full/rec0000") &&
                              Catch::Contains("curation reads every recording there"));

  // A synth.yaml that is not YAML: an I/O error naming the file, not a silent keep.
  std::ofstream(meta, std::ios::binary) << "settings: {seed: [\n";
  config.full.recordings = 1;
  CHECK_THROWS_WITH(synth::synthesize(config, 3, out, 1, false),
                    Catch::Contains("synth_full/rec0000/synth.yaml: cannot read the finished recording's settings"));
}

TEST_CASE("synth: warmup_s starts each recording that much later into the same walk", "[unit][synth]") {
  synth::SynthConfig config = small_config();
  config.full.seconds = 3;
  const synth::Job job = synth::plan_jobs(config, 7).at(0);
  const synth::Scene scene = synth::scene_of(job);
  synth::SynthConfig longer = config;
  longer.full.seconds = 4;
  const synth::Motion whole = synth::motion_of(synth::plan_jobs(longer, 7).at(0), scene, longer);
  config.warmup_s = 1;
  const synth::Motion late = synth::motion_of(job, scene, config);
  REQUIRE(whole.world_from_cam.size() == 120);
  REQUIRE(late.world_from_cam.size() == 90);
  REQUIRE(late.gaze.size() == 90);
  for (size_t i = 0; i < 90; ++i) {
    INFO("frame " << i);
    CHECK((late.world_from_cam[i] - whole.world_from_cam[i + 30]).norm() < 1e-12);
    CHECK((late.gaze[i].target - whole.gaze[i + 30].target).norm() < 1e-12);
    CHECK(late.gaze[i].valid == whole.gaze[i + 30].valid);
  }
  // The first frame is mid-walk, not the walker's resting start.
  CHECK((late.world_from_cam[0] - whole.world_from_cam[0]).norm() > 1e-3);
  // And a finished recording rendered without it is refused by a config that asks for it.
  test::TempDir dir;
  synth::SynthConfig c = tiny_render_config();
  synth::synthesize(c, 3, dir.path().string(), 1, false);
  c.warmup_s = 1;
  CHECK_THROWS_WITH(synth::synthesize(c, 3, dir.path().string(), 1, false),
                    Catch::Contains("warmup_s 0, the config asks for 1"));
}

TEST_CASE("synth: with handling, an object held low in view comes and goes, and the gaze follows it", "[unit][synth]") {
  synth::SynthConfig config = small_config();
  config.full.seconds = 60;
  config.handling = 0.4;
  const synth::Job job = synth::plan_jobs(config, 13).at(0);
  const synth::Scene scene = synth::scene_of(job);
  const synth::Motion m = synth::motion_of(job, scene, config);
  REQUIRE(m.held.size() == m.gaze.size());
  size_t in_view = 0, up = 0, on_held = 0, episodes = 0;
  for (size_t i = 0; i < m.held.size(); ++i) {
    in_view += m.held[i].in_view;
    up += m.held[i].up;
    on_held += m.gaze[i].object == synth::kHeldObject;
    episodes += m.held[i].in_view && (i == 0 || !m.held[i - 1].in_view);
    if (m.gaze[i].object == synth::kHeldObject) REQUIRE(m.held[i].up);  // never fixated while out of reach
  }
  INFO(in_view << " of " << m.held.size() << " frames in view, " << up << " up, " << on_held << " fixated, " << episodes
               << " episodes");
  CHECK(episodes >= 4);
  CHECK(in_view > 0.2 * m.held.size());
  CHECK(in_view < 0.7 * m.held.size());
  CHECK(on_held > 0.6 * up);
  // Rendered, the gaze point of a fixation on it lies on the held object, in the lower half.
  const PinholeIntrinsics k = synth::intrinsics_of(config);
  int checked = 0, on_target = 0;
  for (size_t i = 0; i < m.gaze.size(); i += 15) {
    if (m.gaze[i].object != synth::kHeldObject) continue;
    const Eigen::Matrix4d& pose = m.world_from_cam[i];
    const synth::Scene with = synth::with_held_object(scene, m.held[i], pose);
    REQUIRE(with.objects.size() == scene.objects.size() + 2);
    const Eigen::Vector3d c = (geometry::invert_rigid(pose) * m.gaze[i].target.homogeneous()).head<3>();
    const double u = k.fx * c.x() / c.z() + k.cx, v = k.fy * c.y() / c.z() + k.cy;
    CHECK(v > 0.5 * static_cast<double>(k.height));
    const synth::Frame f = synth::render(with, pose, k);
    ++checked;
    on_target += f.object.at<int32_t>(static_cast<int>(std::lround(v)), static_cast<int>(std::lround(u))) ==
                 static_cast<int32_t>(scene.objects.size());
  }
  INFO(on_target << " of " << checked);
  REQUIRE(checked >= 5);
  CHECK(on_target == checked);
  // Out of view, the scene is the room alone; at 0 the hand never comes up.
  CHECK(synth::with_held_object(scene, synth::HeldObject{}, m.world_from_cam[0]).objects.size() ==
        scene.objects.size());
  config.handling = 0;
  for (const auto& h : synth::motion_of(job, scene, config).held) REQUIRE_FALSE(h.in_view);
  synth::SynthConfig bad;
  CHECK_THROWS_WITH(ConfigReader::read(parse_config_text("handling: 0.95\n", "s.yaml"), bad),
                    Catch::StartsWith("s.yaml:1:11: handling"));
}

TEST_CASE("synth: depth_min_m writes pixels nearer than the sensor's limit invalid and leaves the rest",
          "[unit][synth]") {
  test::TempDir dir;
  synth::SynthConfig c = tiny_render_config();
  c.handling = 0.9;  // a hand up within the 2 s, about 40 cm away: pixels nearer than 0.5 m
  const synth::Job job = synth::plan_jobs(c, 5).at(0);
  synth::write_recording(job, c, (dir / "every").string());
  c.depth_min_m = 0.5;
  synth::write_recording(job, c, (dir / "limited").string());
  const fs::path file = fs::path(job.dataset) / job.id / "depth.mkv";
  const auto every = read_video((dir / "every" / file).string(), PixelLayout::kGray16);
  const auto limited = read_video((dir / "limited" / file).string(), PixelLayout::kGray16);
  REQUIRE(every.size() == limited.size());
  int64_t near = 0, near_kept = 0, far_changed = 0;
  for (size_t i = 0; i < every.size(); ++i) {
    const cv::Mat& a = every[i].image;
    const cv::Mat& b = limited[i].image;
    for (int y = 0; y < a.rows; ++y)
      for (int x = 0; x < a.cols; ++x) {
        const uint16_t mm = a.at<uint16_t>(y, x), got = b.at<uint16_t>(y, x);
        if (mm == 500) continue;  // rounds to the limit from either side
        if (mm > 0 && mm < 500) {
          ++near;
          near_kept += got != 0;
        } else {
          far_changed += got != mm;
        }
      }
  }
  INFO(near << " near pixels");
  REQUIRE(near > 100);
  CHECK(near_kept == 0);
  CHECK(far_changed == 0);
  // Recorded in the settings: a recording without the limit is not resumed into one with it.
  CHECK_THROWS_WITH(synth::synthesize(c, 5, (dir / "every").string(), 1, false),
                    Catch::Contains("depth_min_m 0, the config asks for 0.5"));
  synth::SynthConfig bad;
  CHECK_THROWS_WITH(ConfigReader::read(parse_config_text("depth_min_m: -1\n", "s.yaml"), bad),
                    Catch::StartsWith("s.yaml:1:14: depth_min_m"));
}

TEST_CASE("synth bench: frames rendered alone, then the whole generation into a removed folder", "[unit][synth]") {
  const synth::SynthConfig config = tiny_render_config();  // one recording, 2 s at 30 FPS: 60 frames
  const synth::SynthBenchResult r = synth::bench_synth(config, 3, 1, 10);
  CHECK(r.rendered == 10);
  CHECK(r.render_s > 0);
  CHECK(r.total.recordings_written == 1);
  CHECK(r.total.frames == 60);
  CHECK(synth::bench_synth(config, 3, 1, 1000).rendered == 60);  // no more than the walk has
}
