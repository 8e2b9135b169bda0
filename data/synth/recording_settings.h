#pragma once
// What a synthetic recording's content depends on, written into its synth.yaml so that
// `synth.resume` keeps a finished recording only when the config would render the same one.
// Without the check, a changed config (other sizes, objects, lengths) into the same folder
// silently mixes two datasets.

#include "data/synth/synth.h"

#include <filesystem>
#include <string>
#include <vector>

namespace egom2p::data::synth {

/// One key that changes what write_recording renders, with its value as written to synth.yaml.
struct RecordingSetting {
  std::string key, value;
  std::string absent_means = {};  // a key added later: what a synth.yaml without it was rendered with
};

/// The job's and the config's settings, in a fixed order.
std::vector<RecordingSetting> recording_settings(const Job& job, const SynthConfig& config);

/// The `settings:` line of synth.yaml: a YAML flow map of recording_settings.
std::string settings_line(const Job& job, const SynthConfig& config);

/// Whether the finished recording in `dir` is the one this job would render. Throws UsageError
/// naming the recording and the first setting that differs; returns false (and keeps it) for a
/// recording written before synth.yaml recorded its settings.
bool recording_matches(const std::filesystem::path& dir, const Job& job, const SynthConfig& config);

}  // namespace egom2p::data::synth
