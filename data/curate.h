#pragma once
// Curation: recordings of a dataset layout -> standardized 2 s clips in a clip store. Each
// configured modality curates the recording stream of its name (Modality::curator); the clips are
// planned over the span those streams share, and each clip window is written by every curator
// that can fill it, so the modalities stay the only owners of their streams and file formats.

#include "framework/config/config_visitor.h"
#include "framework/modality/dataset_adapter.h"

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
  std::string adapter = "generic";    // a registered DatasetAdapter
  std::string input;                  // dataset root (or one recording folder)
  std::string dataset = "dataset";    // dataset name in the clip store
  bool input_holds_datasets = false;  // each subfolder of input is a dataset named after it
  double stride_s = 2.0;              // clip start spacing; < 2 s overlaps clips
  double val_fraction = 0.1;          // recordings (not clips) per split, by a seeded hash of the id
  double test_fraction = 0.0;
  std::vector<std::string> val_recordings;  // explicit assignments win over the hash
  std::vector<std::string> test_recordings;
  int64_t workers = 0;                // recordings in parallel; 0 = runtime.threads
  bool resume = true;                 // skip clips that already exist
  double max_frame_error_s = 0.0625;  // |source frame time - clip frame time|, half of 1/8 s
  void visit(ConfigVisitor& v);
};

/// How long a clip lasts and how much of a recording it spans, from the configured modalities:
/// the longest of their clips (frames / fps), and the time from a clip's first sample to its
/// last ((frames - 1) / fps, the longest).
struct ClipTiming {
  double duration_s = 2.0;
  double span_s = 59.0 / 30.0;
};
ClipTiming clip_timing(const std::vector<const Modality*>& modalities);

/// Start times of the clips of a recording: every stride_s over the span all its curated streams
/// share (`stream_times`: name -> sample times). DataError naming the recording when that span
/// is shorter than one clip.
struct ClipPlan {
  double span_start = 0, span_end = 0;
  std::vector<double> starts;
};
ClipPlan plan_clips(const std::string& recording_path,
                    const std::vector<std::pair<std::string, std::vector<double>>>& stream_times,
                    const ClipTiming& timing, double stride_s);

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
  int64_t clips_existing = 0;                         // skipped because complete (resume)
  std::map<std::string, int64_t> modalities_written;  // per modality, clips that have it
  std::map<std::string, int64_t> modalities_dropped;  // per modality, clips it was left out of
  int64_t windows_empty = 0;                          // clip windows where no modality was usable (not written)
  std::vector<std::string> notes;                     // dropped modalities and why (first few)
  std::string error;                                  // non-empty: the recording failed
  bool failed() const { return !error.empty(); }
};

/// Curates one recording into <out>/<dataset>/<split>/: each of `modalities` (the configured
/// plugins) curates the stream of its name, if the recording has one.
RecordingReport curate_recording(const Recording& rec, const std::string& out_root, const std::string& split,
                                 const CurateConfig& config, const std::vector<const Modality*>& modalities);

/// The clip id of clip `index` of a recording: "<recording>_<index:06d>", with characters that
/// a clip name cannot hold replaced by '_'.
std::string clip_id_for(const std::string& recording_id, int64_t index);

}  // namespace egom2p::data
