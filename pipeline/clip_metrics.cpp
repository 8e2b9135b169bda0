#include "pipeline/clip_metrics.h"

#include "framework/clips/clip_store.h"
#include "framework/modality/clip_signal.h"
#include "framework/runtime/error.h"
#include "framework/util/text_util.h"

#include <algorithm>

namespace egom2p::pipeline {
namespace fs = std::filesystem;

std::map<std::string, fs::path> clip_folders(const std::string& path) {
  EGOM2P_CHECK(fs::is_directory(path), IoError, "{}: no such clip folder", path);
  std::map<std::string, fs::path> out;
  if (fs::exists(fs::path(path) / "meta.yaml")) {
    out[fs::path(path).lexically_normal().filename().string()] = path;
    return out;
  }
  for (const auto& e : fs::directory_iterator(path))
    if (e.is_directory() && fs::exists(e.path() / "meta.yaml")) out[e.path().filename().string()] = e.path();
  EGOM2P_CHECK(!out.empty(), DataError, "{}: neither a clip folder (meta.yaml) nor a folder of clip folders", path);
  return out;
}

MetricNetworks parse_metric_networks(const Modality& modality, const std::vector<std::string>& entries) {
  MetricNetworks out;
  const std::vector<std::string> known = modality.metric_networks();
  for (const std::string& entry : entries) {
    std::string name, path;
    EGOM2P_CHECK(split_named_value(entry, name, path), UsageError,
                 "--network '{}': expected metric=path, e.g. fvd=i3d.pt", entry);
    EGOM2P_CHECK(std::count(known.begin(), known.end(), name), UsageError,
                 "--network {}: {} has no such metric (it has: {})", name, modality.name(),
                 known.empty() ? "none" : join(known, ", "));
    out[name] = path;
  }
  return out;
}

namespace {
ClipSignal read_modality(const Modality& modality, const fs::path& dir) {
  const Clip clip = Clip::open(dir);
  EGOM2P_CHECK(clip.has(modality.name()), DataError, "{}: the clip has no {}", dir.string(), modality.name());
  return modality.read(clip);
}
}  // namespace

ClipMetrics compare_clip_folders(const Modality& modality, const ClipMetricsRequest& request) {
  const auto gt = clip_folders(request.gt), pred = clip_folders(request.pred);
  std::vector<ClipSignal> g, p;
  ClipMetrics out;
  for (const auto& [name, dir] : gt) {
    // One clip on each side: compare them whatever their names; otherwise match by clip id.
    const auto match = gt.size() == 1 && pred.size() == 1 ? pred.begin() : pred.find(name);
    if (match == pred.end()) continue;
    g.push_back(read_modality(modality, dir));
    p.push_back(read_modality(modality, match->second));
    out.clips.push_back(name);
    out.each.push_back(modality.metrics(stack_signals({p.back()}), stack_signals({g.back()})));
  }
  EGOM2P_CHECK(!g.empty(), DataError, "{} and {}: no clip ids in common", request.gt, request.pred);
  const ClipSignal gs = stack_signals(g), ps = stack_signals(p);
  out.mean = modality.metrics(ps, gs);
  for (const auto& [k, v] : modality.network_metrics(ps, gs, request.networks)) out.mean[k] = v;
  for (const auto& kv : request.networks)  // a set metric (FVD) needs clips to compare
    EGOM2P_CHECK(out.mean.count(kv.first), DataError, "{}: not computed on {} and {}: {} clip(s) in common", kv.first,
                 request.gt, request.pred, out.clips.size());
  return out;
}

}  // namespace egom2p::pipeline
