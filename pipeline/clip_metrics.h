#pragma once
// A modality's own metrics (the functions eval uses) on clip folders: curated ground truth
// against egom2p predict's clips, per clip and over all of them (`egom2p metrics <modality>`).

#include "framework/modality/modality.h"

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace egom2p::pipeline {

/// A clip folder (it has a meta.yaml) -> itself; a folder of clip folders -> them, by name.
/// IoError when the folder is missing, DataError when it holds no clip.
std::map<std::string, std::filesystem::path> clip_folders(const std::string& path);

/// `metric=path` entries naming the modality's learned metrics' networks (rgb: fvd, lpips);
/// UsageError naming an entry that is malformed or a metric the modality does not have.
MetricNetworks parse_metric_networks(const Modality& modality, const std::vector<std::string>& entries);

struct ClipMetricsRequest {
  std::string gt, pred;  // clip folders, or folders of them
  MetricNetworks networks;
};

struct ClipMetrics {
  std::vector<std::string> clips;                   // the clip ids compared
  std::vector<std::map<std::string, double>> each;  // per clip, in that order
  std::map<std::string, double> mean;               // over all of them, with the network metrics
};

/// Pairs the clips by id (any two when each side has one), reads the modality from both and
/// scores them. DataError when no clip id is common, a clip lacks the modality, or a requested
/// network metric could not be computed on these clips.
ClipMetrics compare_clip_folders(const Modality& modality, const ClipMetricsRequest& request);

}  // namespace egom2p::pipeline
