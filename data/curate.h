#pragma once
// Curation (DESIGN 4.2): recordings of a dataset layout -> standardized 2 s clips in a clip store.
// Each recording is planned into clips over the span its streams share, every stream is
// resampled to the clip time base (DESIGN 4.1), standardized, and written through the modality
// plugins' write(), so the plugins stay the only owners of their file formats.

#include "data/standardize.h"
#include "framework/config_visitor.h"
#include "framework/dataset_adapter.h"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace egom2p {
class Modality;
}

namespace egom2p::data {

/// `curate:` config section.
struct CurateConfig {
  std::string adapter = "generic";  // a registered DatasetAdapter
  std::string input;                // dataset root (or one recording folder)
  std::string dataset = "dataset";  // dataset name in the clip store
  bool input_holds_datasets = false;  // each subfolder of input is a dataset named after it
  double stride_s = 2.0;            // clip start spacing; < 2 s overlaps clips
  double val_fraction = 0.1;        // recordings (not clips) per split, by a seeded hash of the id
  double test_fraction = 0.0;
  std::vector<std::string> val_recordings;   // explicit assignments win over the hash
  std::vector<std::string> test_recordings;
  int64_t workers = 0;              // recordings in parallel; 0 = runtime.threads
  bool resume = true;               // skip clips that already exist
  double max_pose_gap_s = 0.2;      // longest trajectory hole interpolated over (TUM mocap has 0.11 s)
  double max_gaze_gap_s = 0.15;     // longest gaze hole interpolated over (10 Hz sources pass)
  double max_frame_error_s = 0.0625;  // |source frame time - clip frame time|, half of 1/8 s
  double min_depth_m = 0.05;
  double max_depth_m = 20.0;
  DepthFilterOptions depth_filter;  // for recordings with noisy (Kinect) depth
  void visit(ConfigVisitor& v);
};

/// The clip format every clip gets, from the modality configs.
struct ClipFormat {
  int64_t video_frames = 16;
  double video_fps = 8;
  int64_t width = 64, height = 64;
  int64_t stream_frames = 60;
  double stream_fps = 30;
  double duration_s() const { return stream_frames / stream_fps; }
};

/// Start times of the clips of a recording: every stride_s over the span all its streams share.
/// DataError naming the recording when that span is shorter than one clip.
struct ClipPlan {
  double span_start = 0, span_end = 0;
  std::vector<double> starts;
};
ClipPlan plan_clips(const Recording& rec, const ClipFormat& format, double stride_s,
                    const std::vector<double>& video_times);

/// "train", "val" or "test" for a recording id: explicit lists first, then a seeded hash.
/// The split of each recording of one dataset (ids in any order; result in the same order):
/// the pinned lists first, then the others ranked by a seeded hash of their id, the first
/// round(test_fraction N) to test and the next round(val_fraction N) to val, so that small
/// datasets get the fractions they ask for. Adding recordings moves few others.
std::vector<std::string> assign_splits(const std::vector<std::string>& recording_ids, const CurateConfig& config,
                                       uint64_t seed);

/// What curating one recording did.
struct RecordingReport {
  std::string recording;
  std::string split;
  int64_t clips_written = 0;
  int64_t clips_existing = 0;   // skipped because complete (resume)
  std::map<std::string, int64_t> modalities_written;  // per modality, clips that have it
  std::map<std::string, int64_t> modalities_dropped;  // per modality, clips it was left out of
  int64_t windows_empty = 0;       // clip windows where no modality was usable (not written)
  std::vector<std::string> notes;  // dropped modalities and why (first few)
  std::string error;               // non-empty: the recording failed
  bool failed() const { return !error.empty(); }
};

/// Curates one recording into <out>/<dataset>/<split>/. `modalities` maps "rgb", "depth",
/// "gaze", "cam" to the configured plugins that write them (a missing name is not written).
RecordingReport curate_recording(const Recording& rec, const std::string& out_root, const std::string& split,
                                 const CurateConfig& config, const ClipFormat& format,
                                 const std::map<std::string, const Modality*>& modalities);

/// The clip id of clip `index` of a recording: "<recording>_<index:06d>", with characters that
/// a clip name cannot hold replaced by '_'.
std::string clip_id_for(const std::string& recording_id, int64_t index);

}  // namespace egom2p::data
