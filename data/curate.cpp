#include "data/curate.h"

#include "data/depth_codec.h"
#include "data/footage.h"
#include "data/frame_source.h"
#include "data/video_io.h"
#include "framework/config.h"
#include "framework/clip_signal.h"
#include "framework/clip_store.h"
#include "framework/error.h"
#include "framework/geometry.h"
#include "framework/log.h"
#include "framework/modality.h"

#include <ATen/ATen.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <set>

namespace egom2p::data {
namespace fs = std::filesystem;

void CurateConfig::visit(ConfigVisitor& v) {
  v.key("adapter", adapter, "dataset layout of the input: generic, tum_rgbd, aria_mps, or a plugin's").non_empty();
  v.key("input", input, "dataset root folder (or a single recording folder)");
  v.key("dataset", dataset, "dataset name in the clip store: <out>/<dataset>/<split>/<clip>").non_empty();
  v.key("input_holds_datasets", input_holds_datasets,
        "each subfolder of input is one dataset, named after it (e.g. the synth variants)");
  v.key("stride_s", stride_s, "seconds between clip starts (2: back to back; 1: half overlap)").positive();
  v.key("val_fraction", val_fraction, "fraction of recordings in the val split").in_range(0, 1);
  v.key("test_fraction", test_fraction, "fraction of recordings in the test split").in_range(0, 1);
  v.key("val_recordings", val_recordings, "recording ids always in val");
  v.key("test_recordings", test_recordings, "recording ids always in test");
  v.key("workers", workers, "recordings curated in parallel; 0 = runtime.threads").at_least(0);
  v.key("resume", resume, "skip clips that are already complete");
  v.key("max_pose_gap_s", max_pose_gap_s, "longest trajectory gap interpolated over (else cam is dropped)").positive();
  v.key("max_gaze_gap_s", max_gaze_gap_s, "longest gaze gap interpolated over (else marked invalid)").positive();
  v.key("max_frame_error_s", max_frame_error_s, "largest |frame time - clip frame time| (else the video is dropped)").positive();
  v.key("min_depth_m", min_depth_m, "depth at or below is invalid").at_least(0);
  v.key("max_depth_m", max_depth_m, "depth above is invalid").positive();
  if (v.enter("depth_filter", "Kinect-style cleaning of noisy depth (recordings that declare it)")) {
    v.key("closing_kernel", depth_filter.closing_kernel, "morphological closing kernel, px").in_range(1, 31);
    v.key("max_hole_px", depth_filter.max_hole_px, "holes larger than this stay invalid").at_least(0);
    v.key("inpaint_radius", depth_filter.inpaint_radius, "Telea inpainting radius, px").positive();
    v.key("median_kernel", depth_filter.median_kernel, "median filter, 3 or 5").in_range(3, 5);
    v.key("bilateral_diameter", depth_filter.bilateral_diameter, "bilateral filter diameter, px").in_range(1, 15);
    v.key("bilateral_sigma_m", depth_filter.bilateral_sigma_m, "bilateral range sigma, metres").positive();
    v.key("bilateral_sigma_px", depth_filter.bilateral_sigma_px, "bilateral spatial sigma, px").positive();
    v.leave();
  }
  if (v.reading() && val_fraction + test_fraction > 1)
    v.fail("val_fraction", "val_fraction + test_fraction exceed 1");
}

EGOM2P_REGISTER_CONFIG_SECTION(CurateConfig, "curate", "recordings -> standardized clips (egom2p curate)");

namespace {
constexpr double kEps = 1e-6;

std::string sanitize(const std::string& id) {
  std::string out = id;
  for (char& c : out)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
  if (out.empty() || out[0] == '.') out = "r" + out;
  return out;
}

// FNV-1a of the id, finished with splitmix64 so that the top bits mix well for short ids.
uint64_t stable_hash(const std::string& s, uint64_t seed) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  h ^= seed + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
  h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
  return h ^ (h >> 31);
}

// Frame indices for a clip's video times, or a reason when a frame is too far from its time.
std::optional<std::string> frames_for(const std::vector<double>& times, const std::vector<double>& targets,
                                      double max_error, std::vector<int64_t>& indices) {
  indices = nearest_indices(times, targets);
  for (size_t j = 0; j < targets.size(); ++j) {
    const double error = std::abs(times[static_cast<size_t>(indices[j])] - targets[j]);
    if (error > max_error + kEps)
      return fmt::format("no frame near t = {:.3f} s (nearest {:.3f} s away, at most {:.3f} s): too sparse",
                         targets[j], error, max_error);
  }
  return std::nullopt;
}

}  // namespace

std::string clip_id_for(const std::string& recording_id, int64_t index) {
  return fmt::format("{}_{:06d}", sanitize(recording_id), index);
}

std::vector<std::string> assign_splits(const std::vector<std::string>& ids, const CurateConfig& c, uint64_t seed) {
  auto pinned = [](const std::vector<std::string>& list, const std::string& id) {
    return std::find(list.begin(), list.end(), id) != list.end();
  };
  const auto n = static_cast<double>(ids.size());
  int64_t test_left = std::llround(c.test_fraction * n), val_left = std::llround(c.val_fraction * n);
  std::vector<std::string> out(ids.size(), "train");
  std::vector<std::pair<uint64_t, size_t>> ranked;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (pinned(c.test_recordings, ids[i])) {
      out[i] = "test";
      --test_left;
    } else if (pinned(c.val_recordings, ids[i])) {
      out[i] = "val";
      --val_left;
    } else {
      ranked.emplace_back(stable_hash(ids[i], seed), i);
    }
  }
  std::sort(ranked.begin(), ranked.end());
  for (const auto& [hash, i] : ranked) {
    if (test_left > 0) {
      out[i] = "test";
      --test_left;
    } else if (val_left > 0) {
      out[i] = "val";
      --val_left;
    }
  }
  return out;
}

ClipPlan plan_clips(const Recording& rec, const ClipFormat& format, double stride_s,
                    const std::vector<double>& video_times) {
  ClipPlan plan;
  plan.span_start = -INFINITY;
  plan.span_end = INFINITY;
  std::vector<std::string> spans;
  auto cover = [&](const std::vector<double>& t, const char* what) {
    if (t.empty()) return;
    plan.span_start = std::max(plan.span_start, t.front());
    plan.span_end = std::min(plan.span_end, t.back());
    spans.push_back(fmt::format("{} {:.3f}..{:.3f} s", what, t.front(), t.back()));
  };
  if (rec.rgb) cover(video_times, "rgb");
  if (rec.depth) cover(rec.depth->t, "depth");
  if (rec.cam) cover(rec.cam->t, "cam");
  if (rec.gaze) cover(rec.gaze->t, "gaze");
  EGOM2P_CHECK(!spans.empty(), DataError, "{}: no timed stream", rec.path);
  // The last stream sample of a clip is at (N - 1) / fps; video frames end earlier.
  const double need = (format.stream_frames - 1) / format.stream_fps;
  const double shared = plan.span_end - plan.span_start;
  EGOM2P_CHECK(shared + kEps >= need, DataError,
               "{}: recording shorter than one clip: its streams share {:.3f} s ({}), a clip needs {:.3f} s",
               rec.path, std::max(0.0, shared), fmt::join(spans, ", "), need);
  for (double s = plan.span_start; s + need <= plan.span_end + kEps; s += stride_s) plan.starts.push_back(s);
  return plan;
}

RecordingReport curate_recording(const Recording& rec, const std::string& out_root, const std::string& split,
                                 const CurateConfig& config, const ClipFormat& format,
                                 const std::map<std::string, const Modality*>& modalities) {
  RecordingReport report;
  report.recording = rec.id;
  report.split = split;
  auto plugin = [&](const char* name) -> const Modality* {
    auto it = modalities.find(name);
    return it == modalities.end() ? nullptr : it->second;
  };
  auto note = [&](std::string message) {
    if (report.notes.size() < 8) report.notes.push_back(std::move(message));
  };
  const ClipStore store(out_root);
  const std::string dataset = config.dataset;
  const std::string prefix = sanitize(rec.id) + "_";
  for (const std::string other : {"train", "val", "test"}) {
    if (other == split) continue;
    for (const std::string& id : store.clip_ids(dataset, other))
      EGOM2P_CHECK(id.rfind(prefix, 0) != 0, DataError,
                   "recording {} already has clips in split '{}' ({}); curating it into '{}' would put it in "
                   "two splits: remove them or restore the split settings",
                   rec.id, other, store.clip_dir(dataset, other, id).string(), split);
  }

  // Geometry of the video streams: resize + centre crop to the clip size.
  std::optional<CropResize> rgb_crop, depth_crop;
  std::unique_ptr<FrameSource> rgb, depth;
  if (rec.rgb && plugin("rgb")) {
    const cv::Size size = frame_size(*rec.rgb, PixelLayout::kRgb8);
    rgb_crop = CropResize::plan(size.width, size.height, format.width, format.height);
    rgb = std::make_unique<FrameSource>(*rec.rgb, PixelLayout::kRgb8,
                                        [c = *rgb_crop](const cv::Mat& m) { return c.apply(m, false); });
    rgb->decode_at(rgb_crop->resized_width(), rgb_crop->resized_height(),
                   [c = *rgb_crop](const cv::Mat& m) { return c.crop(m); });
  }
  if (rec.depth && plugin("depth")) {
    const cv::Size size = frame_size(*rec.depth, PixelLayout::kGray16);
    depth_crop = CropResize::plan(size.width, size.height, format.width, format.height);
    const double scale = rec.depth->depth_scale;
    const bool noisy = rec.noisy_depth;
    const DepthFilterOptions filter = config.depth_filter;
    depth = std::make_unique<FrameSource>(*rec.depth, PixelLayout::kGray16, [=, c = *depth_crop](const cv::Mat& m) {
      cv::Mat metres = depth_to_metres(m, scale, "depth frame");
      if (noisy) metres = clean_kinect_depth(metres, filter);
      return c.apply(metres, /*nearest=*/true);
    });
  }
  const ClipPlan plan = plan_clips(rec, format, config.stride_s, rgb ? rgb->times() : std::vector<double>{});
  const PinholeIntrinsics* intrinsics = rec.intrinsics ? &*rec.intrinsics : nullptr;
  auto video_times = [&](double start) {
    std::vector<double> t;
    for (int64_t j = 0; j < format.video_frames; ++j) t.push_back(start + j / format.video_fps);
    return t;
  };
  auto clip_exists = [&](size_t index) {
    return config.resume && store.contains(dataset, split, clip_id_for(rec.id, static_cast<int64_t>(index)));
  };
  for (FrameSource* source : {rgb.get(), depth.get()}) {
    if (!source) continue;
    std::set<int64_t> needed;
    for (size_t index = 0; index < plan.starts.size(); ++index)
      if (!clip_exists(index))
        for (int64_t i : nearest_indices(source->times(), video_times(plan.starts[index]))) needed.insert(i);
    source->set_needed(std::move(needed));
  }

  for (size_t index = 0; index < plan.starts.size(); ++index) {
    const double start = plan.starts[index];
    ClipMeta meta;
    meta.dataset = dataset;
    meta.split = split;
    meta.clip_id = clip_id_for(rec.id, static_cast<int64_t>(index));
    meta.source_recording = rec.id;
    meta.source_start_s = start;
    meta.duration_s = format.duration_s();
    if (clip_exists(index)) {
      ++report.clips_existing;
      continue;
    }
    const std::vector<double> video_t = video_times(start);
    const std::vector<double> stream_t = clip_times(start, format.stream_frames, format.stream_fps);
    ClipWriter writer(out_root, meta);
    std::vector<std::string> written;

    if (rgb) {
      std::vector<int64_t> idx;
      if (auto why = frames_for(rgb->times(), video_t, config.max_frame_error_s, idx)) {
        ++report.modalities_dropped["rgb"];
        note(fmt::format("{}: rgb dropped: {}", meta.clip_id, *why));
      } else {
        std::vector<cv::Mat> frames;
        for (int64_t i : idx) frames.push_back(rgb->get(i));
        rgb->release_before(idx.front());
        plugin("rgb")->write(writer, {rgb_tensor(frames), at::ones({format.video_frames}, at::kBool)});
        written.push_back("rgb");
      }
    }
    if (depth) {
      std::vector<int64_t> idx;
      if (auto why = frames_for(depth->times(), video_t, config.max_frame_error_s, idx)) {
        ++report.modalities_dropped["depth"];
        note(fmt::format("{}: depth dropped: {}", meta.clip_id, *why));
      } else {
        std::vector<cv::Mat> inv;
        for (int64_t i : idx) inv.push_back(inverse_depth(depth->get(i), config.min_depth_m, config.max_depth_m));
        depth->release_before(idx.front());
        try {
          const ClipSignal signal = depth_signal(inv);
          writer.meta().depth = DepthNormalization{signal.range[0].item<double>(), signal.range[1].item<double>()};
          plugin("depth")->write(writer, signal);
          written.push_back("depth");
        } catch (const DataError& e) {
          writer.meta().depth.reset();
          ++report.modalities_dropped["depth"];
        note(fmt::format("{}: depth dropped: {}", meta.clip_id, e.what()));
        }
      }
    }
    // Gaze points are normalized to the recording's camera image; they follow its crop.
    const CropResize* video_crop = rgb_crop ? &*rgb_crop : depth_crop ? &*depth_crop : nullptr;
    if (rec.gaze && plugin("gaze")) {
      GazeStream g = resample_gaze(*rec.gaze, stream_t, config.max_gaze_gap_s);
      at::Tensor values = at::empty({format.stream_frames, 2}, at::kFloat);
      at::Tensor valid = at::empty({format.stream_frames}, at::kBool);
      for (int64_t k = 0; k < format.stream_frames; ++k) {
        Eigen::Vector2d p = g.point[static_cast<size_t>(k)];
        bool ok = g.valid[static_cast<size_t>(k)];
        if (video_crop && p.allFinite()) {  // into the cropped image; outside it: kept, marked invalid
          p = video_crop->apply_normalized(p);
          ok = ok && inside_image(p);
        }
        values[k][0] = static_cast<float>(p.x());
        values[k][1] = static_cast<float>(p.y());
        valid[k] = ok;
      }
      plugin("gaze")->write(writer, {values, valid});
      written.push_back("gaze");
    }
    if (rec.cam && plugin("cam")) {
      try {
        const auto poses = geometry::relative_to_first(resample_poses(*rec.cam, stream_t, config.max_pose_gap_s, rec.path));
        at::Tensor values = at::empty({format.stream_frames, 9}, at::kFloat);
        for (int64_t k = 0; k < format.stream_frames; ++k) {
          const geometry::Vector9d nine = geometry::pose_to_9d(poses[static_cast<size_t>(k)]);
          for (int c = 0; c < 9; ++c) values[k][c] = static_cast<float>(nine[c]);
        }
        plugin("cam")->write(writer, {values, at::ones({format.stream_frames}, at::kBool)});
        written.push_back("cam");
      } catch (const DataError& e) {
        ++report.modalities_dropped["cam"];
        note(fmt::format("{}: cam dropped: {}", meta.clip_id, e.what()));
      }
    }
    if (written.empty()) {  // nothing usable in this window: no clip
      ++report.windows_empty;
      continue;
    }
    const bool has_video = std::count(written.begin(), written.end(), "rgb") || std::count(written.begin(), written.end(), "depth");
    if (has_video && intrinsics) {
      const CropResize& c = rgb_crop ? *rgb_crop : *depth_crop;
      // Intrinsics are given for their own image size; bring them to the cropped stream's.
      PinholeIntrinsics k = *intrinsics;
      if (k.width != c.src_width || k.height != c.src_height) {
        const double sx = static_cast<double>(c.src_width) / k.width, sy = static_cast<double>(c.src_height) / k.height;
        k = {k.fx * sx, k.fy * sy, (k.cx + 0.5) * sx - 0.5, (k.cy + 0.5) * sy - 0.5, c.src_width, c.src_height};
      }
      writer.meta().intrinsics = c.apply(k);
    }
    writer.commit();
    ++report.clips_written;
    for (const auto& m : written) ++report.modalities_written[m];
  }
  if (report.clips_written + report.clips_existing == 0)
    report.error = report.notes.empty() ? "no clip could be written" : "no clip could be written: " + report.notes.front();
  return report;
}

}  // namespace egom2p::data
