#pragma once
// `egom2p curate` over a whole dataset: recordings in parallel, a progress bar, a failing
// recording reported and skipped (or fail-fast), and a summary written next to the clips.

#include "data/curate.h"

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p::data {

struct CurateRunOptions {
  std::string out_root;  // clip store root (the config's `out`)
  uint64_t seed = 0;     // split assignment
  int64_t workers = 1;
  bool fail_fast = false;
  bool progress = true;
};

struct CurateSummary {
  std::string dataset;
  std::vector<RecordingReport> recordings;  // in recording order
  int64_t clips_written = 0, clips_existing = 0, failed = 0;
  std::string summary_path;  // <out>/<dataset>/curate_summary.yaml
};

/// Curates every recording the adapter lists under config.input. Errors of single recordings
/// are collected (the first one rethrown with fail_fast); the summary is written either way.
CurateSummary curate_dataset(const CurateConfig& config, const std::vector<const Modality*>& modalities,
                             const CurateRunOptions& options);

/// curate_dataset for the input, or with config.input_holds_datasets for each subfolder of it
/// as a dataset of that name (sorted). One summary per dataset.
std::vector<CurateSummary> curate_all(const CurateConfig& config, const std::vector<const Modality*>& modalities,
                                      const CurateRunOptions& options);

/// The summary as YAML (what curate_summary.yaml holds).
std::string format_curate_summary(const CurateConfig& config, const CurateSummary& summary);

}  // namespace egom2p::data
