#pragma once
// `egom2p synth` (design.md §4.3): deterministic synthetic egocentric recordings in the `generic`
// layout: per recording a procedural room, a walking head-mounted camera with exact poses,
// salient-object gaze, rendered RGB and metric depth at 30 FPS. Dataset variants mirror the
// paper's Table 1 coverage (missing modalities, noisy depth) and differ in size.

#include "data/synth/motion.h"
#include "data/synth/scene.h"
#include "framework/config/config_visitor.h"
#include "framework/modality/intrinsics.h"

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p::data::synth {

/// One dataset of recordings that share which streams they have.
struct Variant {
  int64_t recordings = 0;  // 0: the variant is not generated
  double seconds = 30;
  bool rgb = true, depth = true, gaze = true, cam = true;
  bool noisy_depth = false;
  void visit(ConfigVisitor& v);
};

/// `synth:` config section.
struct SynthConfig {
  int64_t width = 80, height = 64;  // rendered size; curation crops the clip size from it
  double fps = 30;
  double hfov_deg = 80;
  int64_t crf = 12;          // H.264 quality of video.mp4
  double salient_scale = 1;  // size of the salient objects the gaze fixates (1: half-sizes 6-13 cm)
  double warmup_s = 0;       // simulated, not rendered, before each recording's first frame
  double handling = 0;       // share of the time an object is held in view (0: never)
  double depth_min_m = 0;    // the depth sensor's near limit: nearer pixels are invalid (0: none)
  int64_t workers = 0;       // recordings in parallel; 0 = runtime.threads
  bool resume = true;        // finished recordings are kept
  Variant full{8, 30};
  Variant nogaze{4, 30, true, true, false, true};
  Variant nodepth{4, 20, true, false, true, true};
  Variant noisy{3, 20, true, true, true, true, true};
  void visit(ConfigVisitor& v);
};

/// One recording to generate.
struct Job {
  std::string dataset;  // "synth_full", ...
  std::string id;       // recording folder name
  uint64_t seed = 0;
  double salient_scale = 1;  // SynthConfig's
  Variant variant;
};

/// Every recording of the config, in a fixed order; seeds derive from `seed` and the names.
std::vector<Job> plan_jobs(const SynthConfig& config, uint64_t seed);

/// The scene and motion of a job (what write_recording renders), for tests and previews.
Scene scene_of(const Job& job);
Motion motion_of(const Job& job, const Scene& scene, const SynthConfig& config);
PinholeIntrinsics intrinsics_of(const SynthConfig& config);

/// Writes <out>/<dataset>/<id>/ atomically; returns the number of frames rendered.
int64_t write_recording(const Job& job, const SynthConfig& config, const std::string& out_root);

struct SynthSummary {
  int64_t recordings_written = 0, recordings_existing = 0, frames = 0;
  double seconds = 0;
};
/// All jobs, in parallel over recordings, with a progress bar.
SynthSummary synthesize(const SynthConfig& config, uint64_t seed, const std::string& out_root, int64_t workers,
                        bool progress);

/// An image of frame `index` of a job for docs: RGB | colour-mapped depth, gaze marked.
void write_preview(const Job& job, const SynthConfig& config, int64_t index, const std::string& png_path);

}  // namespace egom2p::data::synth
