#include "data/synth/synth.h"

#include "data/synth/kinect_noise.h"
#include "data/synth/recording_settings.h"
#include "data/synth/render.h"
#include "data/video_io.h"
#include "framework/config/config.h"
#include "framework/io/atomic_write.h"
#include "framework/runtime/error.h"
#include "framework/runtime/log.h"
#include "framework/runtime/parallel.h"
#include "framework/runtime/progress_bar.h"
#include "framework/util/geometry.h"

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <filesystem>
#include <mutex>
#include <set>

namespace egom2p::data::synth {
namespace fs = std::filesystem;

void Variant::visit(ConfigVisitor& v) {
  v.key("recordings", recordings, "recordings of this variant (0: none)").at_least(0);
  v.key("seconds", seconds, "length of each recording").in_range(2, 3600);
  v.key("rgb", rgb, "write video.mp4");
  v.key("depth", depth, "write depth.mkv");
  v.key("gaze", gaze, "write gaze.csv");
  v.key("cam", cam, "write trajectory.csv");
  v.key("noisy_depth", noisy_depth, "Kinect-like depth noise (curation cleans it)");
}

void SynthConfig::visit(ConfigVisitor& v) {
  v.key("width", width, "rendered width, pixels").in_range(16, 4096);
  v.key("height", height, "rendered height, pixels").in_range(16, 4096);
  v.key("fps", fps, "recording frame rate (all streams)").positive();
  v.key("hfov_deg", hfov_deg, "horizontal field of view").in_range(20, 150);
  v.key("crf", crf, "H.264 quality of video.mp4").in_range(0, 51);
  v.key("salient_scale", salient_scale,
        "size of the salient objects the gaze fixates, times half-sizes of 6-13 cm (the tiny tokenizers' 8 x 8-pixel "
        "cells need about 2.5 to carry them at 64 x 64)")
      .in_range(0.1, 10.0);
  v.key("warmup_s", warmup_s,
        "seconds of walking simulated (not rendered) before each recording starts, so that short recordings do not "
        "all begin at rest")
      .in_range(0.0, 600.0);
  v.key("handling", handling,
        "share of the time a hand holds a small coloured object in the lower part of the view, which the gaze "
        "then mostly fixates (design.md §4.3: hands/objects near the camera; 0: never)")
      .in_range(0.0, 0.9);
  v.key("depth_min_m", depth_min_m,
        "the depth sensor's near limit in metres: nearer pixels are written invalid (0), as a time-of-flight or "
        "structured-light sensor returns nothing there (Kinect: 0.5); 0: every pixel has depth")
      .in_range(0.0, 5.0);
  v.key("workers", workers, "recordings in parallel; 0 = runtime.threads").at_least(0);
  v.key("resume", resume, "keep recordings that are already complete");
  v.section("full", full);
  v.section("nogaze", nogaze);
  v.section("nodepth", nodepth);
  v.section("noisy", noisy);
  if (v.reading() && ((width % 2) || (height % 2))) v.fail("width", "width and height must be even (H.264)");
}

EGOM2P_REGISTER_CONFIG_SECTION(SynthConfig, "synth", "synthetic egocentric recordings (egom2p synth)");

namespace {
// The dataset folder of each variant: full, nogaze, nodepth, noisy.
constexpr const char* kDatasets[] = {"synth_full", "synth_nogaze", "synth_nodepth", "synth_noisy"};

uint64_t mix(uint64_t h) {
  h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
  h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
  return h ^ (h >> 31);
}
uint64_t seed_of(uint64_t seed, const std::string& name) {
  uint64_t h = mix(seed + 0x9E3779B97F4A7C15ull);
  for (unsigned char c : name) h = mix(h ^ c);
  return h;
}
}  // namespace

std::vector<Job> plan_jobs(const SynthConfig& c, uint64_t seed) {
  std::vector<Job> jobs;
  const Variant* variants[] = {&c.full, &c.nogaze, &c.nodepth, &c.noisy};  // in kDatasets' order
  for (size_t d = 0; d < std::size(kDatasets); ++d)
    for (int64_t i = 0; i < variants[d]->recordings; ++i) {
      const Variant* v = variants[d];
      Job job;
      job.dataset = kDatasets[d];
      job.id = fmt::format("rec{:04d}", i);
      job.seed = seed_of(seed, job.dataset + "/" + job.id);
      job.salient_scale = c.salient_scale;
      job.variant = *v;
      jobs.push_back(job);
    }
  return jobs;
}

Scene scene_of(const Job& job) { return generate_scene(job.seed, job.salient_scale); }

PinholeIntrinsics intrinsics_of(const SynthConfig& c) { return intrinsics_for(c.width, c.height, c.hfov_deg); }

Motion motion_of(const Job& job, const Scene& scene, const SynthConfig& c) {
  const auto frames = static_cast<int64_t>(std::llround(job.variant.seconds * c.fps));
  // The walker starts at rest, facing its first goal, with a saccade due at once; a recording
  // that begins `warmup_s` later begins mid-walk, as a window of a longer one would.
  const auto warmup = static_cast<int64_t>(std::llround(c.warmup_s * c.fps));
  Motion m = simulate_motion(scene, warmup + frames, c.fps, intrinsics_of(c), mix(job.seed + 1), c.handling);
  m.world_from_cam.erase(m.world_from_cam.begin(), m.world_from_cam.begin() + warmup);
  m.gaze.erase(m.gaze.begin(), m.gaze.begin() + warmup);
  m.held.erase(m.held.begin(), m.held.begin() + warmup);
  return m;
}

namespace {
/// The recording's own description (recording.yaml): intrinsics, depth scale, the axes of its streams.
std::string recording_yaml(const Job& job, const PinholeIntrinsics& k) {
  return fmt::format(
      "# egom2p synth: {} {} (seed {})\n"
      "intrinsics: {{fx: {}, fy: {}, cx: {}, cy: {}, width: {}, height: {}}}\n"
      "depth_scale: 1000\nnoisy_depth: {}\n"
      "trajectory: {{camera_axes: RUB, direction: world_from_cam, units: m}}\n"
      "gaze: {{ray_axes: RDF}}\n",
      job.dataset, job.id, job.seed, k.fx, k.fy, k.cx, k.cy, k.width, k.height,
      job.variant.noisy_depth ? "true" : "false");
}

/// The scene behind the recording (synth.yaml): seed, settings, the room and its objects.
std::string scene_yaml(const Job& job, const SynthConfig& c, const Scene& scene) {
  std::string meta =
      fmt::format("seed: {}\nvariant: {}\nseconds: {}\n{}room: [{}, {}, {}]\nobjects:\n", job.seed, job.dataset,
                  job.variant.seconds, settings_line(job, c), scene.size.x(), scene.size.y(), scene.size.z());
  for (size_t i = 1; i < scene.objects.size(); ++i) {
    const Object& o = scene.objects[i];
    meta += fmt::format("  - {{id: {}, name: {}, salient: {}, center: [{:.3f}, {:.3f}, {:.3f}]}}\n", i, o.name,
                        o.salient ? "true" : "false", o.center.x(), o.center.y(), o.center.z());
  }
  return meta;
}

/// One trajectory.csv row: stored in OpenGL axes, as many capture tools do; curation converts it.
std::string trajectory_row(double t, const Eigen::Matrix4d& pose) {
  const Eigen::Matrix4d gl_from_cv = Eigen::Vector4d(1, -1, -1, 1).asDiagonal();
  const Eigen::Matrix4d gl = pose * gl_from_cv;
  const Eigen::Quaterniond q(Eigen::Matrix3d(gl.topLeftCorner<3, 3>()));
  return fmt::format("{},{},{},{},{},{},{},{}\n", t, gl(0, 3), gl(1, 3), gl(2, 3), q.x(), q.y(), q.z(), q.w());
}

/// One gaze.csv row: the unit ray in the camera and the distance, NaN while invalid or behind.
std::string gaze_row(double t, const Eigen::Matrix4d& pose, const GazeSample& g) {
  const Eigen::Vector3d in_cam = (geometry::invert_rigid(pose) * g.target.homogeneous()).head<3>();
  if (!(g.valid && in_cam.z() > 0)) return fmt::format("{},nan,nan,nan,nan\n", t);
  const double distance = in_cam.norm();
  const Eigen::Vector3d d = in_cam / distance;
  return fmt::format("{},{},{},{},{}\n", t, d.x(), d.y(), d.z(), distance);
}

/// The recording's videos: colour (H.264) and depth in millimetres (16-bit FFV1), where the
/// variant has them.
struct RecordingVideos {
  std::unique_ptr<VideoWriter> rgb, depth;
  RecordingVideos(const fs::path& dir, const Variant& v, const SynthConfig& c, const PinholeIntrinsics& k) {
    if (v.rgb) {
      VideoEncodeOptions o;
      o.fps = c.fps;
      o.crf = c.crf;
      o.preset = "veryfast";
      rgb = std::make_unique<VideoWriter>((dir / "video.mp4").string(), k.width, k.height, o);
    }
    if (v.depth) {
      VideoEncodeOptions o;
      o.codec = VideoEncodeOptions::Codec::kFfv1Gray16;
      o.fps = c.fps;
      depth = std::make_unique<VideoWriter>((dir / "depth.mkv").string(), k.width, k.height, o);
    }
  }
  void write(const Frame& f, const Job& job, const SynthConfig& c, int64_t i) {
    if (rgb) rgb->write(f.rgb);
    if (!depth) return;
    const cv::Mat metres =
        job.variant.noisy_depth ? kinect_noise(f.depth, mix(job.seed ^ static_cast<uint64_t>(i))) : f.depth;
    cv::Mat mm;
    metres.convertTo(mm, CV_16U, 1000.0);                        // saturates at 65.535 m; 0 stays invalid
    if (c.depth_min_m > 0) mm.setTo(0, metres < c.depth_min_m);  // too near for the sensor: no return
    depth->write(mm);
  }
  void finish() {
    if (rgb) rgb->finish();
    if (depth) depth->finish();
  }
};
}  // namespace

int64_t write_recording(const Job& job, const SynthConfig& c, const std::string& out_root) {
  const fs::path final_dir = fs::path(out_root) / job.dataset / job.id;
  fs::create_directories(final_dir.parent_path());
  AtomicDir dir(final_dir);
  const fs::path tmp = dir.temp_path();
  const Scene scene = scene_of(job);
  const Motion motion = motion_of(job, scene, c);
  const PinholeIntrinsics k = intrinsics_of(c);
  const auto n = static_cast<int64_t>(motion.world_from_cam.size());
  const Variant& v = job.variant;
  write_file_atomic(tmp / "recording.yaml", recording_yaml(job, k));
  RecordingVideos videos(tmp, v, c, k);
  std::string trajectory = "t,tx,ty,tz,qx,qy,qz,qw\n";
  std::string gaze = "t,dx,dy,dz,depth\n";
  for (int64_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / c.fps;
    const auto f = static_cast<size_t>(i);
    const Eigen::Matrix4d& pose = motion.world_from_cam[f];
    if (v.rgb || v.depth) videos.write(render(with_held_object(scene, motion.held[f], pose), pose, k), job, c, i);
    if (v.cam) trajectory += trajectory_row(t, pose);
    if (v.gaze) gaze += gaze_row(t, pose, motion.gaze[f]);
  }
  videos.finish();
  if (v.cam) write_file_atomic(tmp / "trajectory.csv", trajectory);
  if (v.gaze) write_file_atomic(tmp / "gaze.csv", gaze);
  write_file_atomic(tmp / "synth.yaml", scene_yaml(job, c, scene));
  dir.commit();
  return n;
}

namespace {
// Recordings in the folder that this config does not plan (say, from a run with more of them)
// are not removed, but curation would read them too: say so.
void warn_unplanned_recordings(const std::vector<Job>& jobs, const std::string& out_root) {
  std::set<fs::path> planned;
  for (const Job& job : jobs) planned.insert(fs::path(out_root) / job.dataset / job.id);
  int64_t extra = 0;
  fs::path example;
  std::error_code ec;
  for (const char* dataset : kDatasets) {
    const fs::path folder = fs::path(out_root) / dataset;
    if (!fs::is_directory(folder, ec)) continue;
    for (const auto& entry : fs::directory_iterator(folder, ec))
      if (fs::exists(entry.path() / "recording.yaml") && !planned.count(entry.path())) {
        if (extra++ == 0) example = entry.path();
      }
  }
  if (extra > 0)
    log::warn("synth: {} recordings in {} are not in this config (e.g. {}); curation reads every recording there",
              extra, out_root, example.string());
}
}  // namespace

SynthSummary synthesize(const SynthConfig& config, uint64_t seed, const std::string& out_root, int64_t workers,
                        bool progress) {
  const std::vector<Job> jobs = plan_jobs(config, seed);
  EGOM2P_CHECK(!jobs.empty(), UsageError, "synth: every variant has 0 recordings");
  SynthSummary summary;
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<ProgressBar> bar;
  if (progress) {
    ProgressBarOptions o;
    o.label = "synth";
    o.unit = "recordings";
    bar = std::make_unique<ProgressBar>(static_cast<int64_t>(jobs.size()), o);
  }
  // Decide what resume keeps before rendering anything, so a config that no longer matches the
  // folder fails at once instead of after the recordings it does match.
  std::vector<char> keep(jobs.size(), 0);
  int64_t unchecked = 0;
  if (config.resume)
    for (size_t i = 0; i < jobs.size(); ++i) {
      const fs::path dir = fs::path(out_root) / jobs[i].dataset / jobs[i].id;
      if (!fs::exists(dir / "recording.yaml")) continue;
      keep[i] = 1;
      if (!recording_matches(dir, jobs[i], config)) ++unchecked;
    }
  if (unchecked > 0)
    log::warn(
        "synth: kept {} finished recordings in {} written before synth.yaml recorded their settings; they were "
        "not compared with this config",
        unchecked, out_root);
  warn_unplanned_recordings(jobs, out_root);
  std::mutex mutex;
  if (std::min<int64_t>(workers, static_cast<int64_t>(jobs.size())) > 1) cv::setNumThreads(1);
  parallel_for(jobs.size(), workers, [&](size_t i) {
    const Job& job = jobs[i];
    const bool existing = keep[i] != 0;
    const int64_t frames = existing ? 0 : write_recording(job, config, out_root);
    std::lock_guard<std::mutex> lock(mutex);
    (existing ? summary.recordings_existing : summary.recordings_written) += 1;
    summary.frames += frames;
    if (bar) bar->advance(1, fmt::format("{} frames", summary.frames));
  });  // on an error the bar's destructor ends its line
  if (bar) bar->finish();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

void write_preview(const Job& job, const SynthConfig& config, int64_t index, const std::string& png_path) {
  const Scene scene = scene_of(job);
  const Motion motion = motion_of(job, scene, config);
  EGOM2P_CHECK(index >= 0 && index < static_cast<int64_t>(motion.world_from_cam.size()), UsageError,
               "synth preview: frame {} is outside the recording", index);
  const PinholeIntrinsics k = intrinsics_of(config);
  // From `index` on, the first frame that fixates a salient or held object (what the docs should show).
  for (int64_t i = index; i < static_cast<int64_t>(motion.gaze.size()); ++i) {
    const GazeSample& g = motion.gaze[static_cast<size_t>(i)];
    if (g.valid && (g.object >= 0 || g.object == kHeldObject) && !g.saccade) {
      index = i;
      break;
    }
  }
  const Eigen::Matrix4d& pose = motion.world_from_cam[static_cast<size_t>(index)];
  const Frame f = render(with_held_object(scene, motion.held[static_cast<size_t>(index)], pose), pose, k);
  cv::Mat bgr, inv, depth_u8, depth_colour;
  cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
  cv::divide(1.0, f.depth, inv);
  cv::patchNaNs(inv, 0);
  double lo = 0, hi = 0;
  cv::minMaxLoc(inv, &lo, &hi, nullptr, nullptr, f.depth > 0);
  inv.convertTo(depth_u8, CV_8U, 255.0 / std::max(1e-6, hi - lo), -lo * 255.0 / std::max(1e-6, hi - lo));
  cv::applyColorMap(depth_u8, depth_colour, cv::COLORMAP_TURBO);
  const GazeSample& g = motion.gaze[static_cast<size_t>(index)];
  const Eigen::Vector3d c = (geometry::invert_rigid(pose) * g.target.homogeneous()).head<3>();
  if (g.valid && c.z() > 0) {
    const cv::Point p(static_cast<int>(k.fx * c.x() / c.z() + k.cx), static_cast<int>(k.fy * c.y() / c.z() + k.cy));
    const int r = std::max(3, static_cast<int>(k.width / 40));
    for (cv::Mat* m : {&bgr, &depth_colour}) {
      cv::circle(*m, p, r + 1, {0, 0, 0}, 2, cv::LINE_AA);
      cv::circle(*m, p, r, {255, 255, 255}, 2, cv::LINE_AA);
    }
  }
  cv::Mat both;
  cv::hconcat(bgr, depth_colour, both);
  std::vector<uchar> png;
  cv::imencode(".png", both, png);
  write_file_atomic(png_path, std::string(png.begin(), png.end()));
}

}  // namespace egom2p::data::synth
