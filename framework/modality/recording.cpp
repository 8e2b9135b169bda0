#include "framework/modality/recording.h"

#include "framework/runtime/error.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

namespace egom2p {
namespace {
constexpr double kTimeEps = 1e-6;  // seconds: targets this close to a sample are on it

struct KindName {
  std::string operator()(const FrameStream&) const { return "frame stream"; }
  std::string operator()(const PoseStream&) const { return "pose stream"; }
  std::string operator()(const PointStream&) const { return "image-point stream"; }
  std::string operator()(const ValueStream&) const { return "value stream"; }
};
}  // namespace

std::string stream_kind(const RecordingStream& stream) { return std::visit(KindName{}, stream); }

std::vector<std::string> Recording::stream_names() const {
  std::vector<std::string> names;
  for (const auto& kv : streams) names.push_back(kv.first);
  return names;
}

void Recording::wrong_kind(const std::string& name, const std::string& reader, const RecordingStream& expected) const {
  throw DataError(fmt::format("{}: stream '{}' is a {}, but {} reads a {}", path, name, stream_kind(streams.at(name)),
                              reader, stream_kind(expected)));
}

std::vector<double> clip_times(double start, int64_t count, double fps) {
  std::vector<double> t(static_cast<size_t>(count));
  for (int64_t k = 0; k < count; ++k) t[static_cast<size_t>(k)] = start + static_cast<double>(k) / fps;
  return t;
}

size_t nearest_sample(const std::vector<double>& t, double x) {
  const size_t i = static_cast<size_t>(std::lower_bound(t.begin(), t.end(), x) - t.begin());
  if (i == t.size()) return t.size() - 1;
  if (i > 0 && std::abs(x - t[i - 1]) <= std::abs(t[i] - x)) return i - 1;
  return i;
}

SamplePosition locate_sample(const std::vector<double>& t, const std::vector<bool>& valid, double x, double max_gap_s) {
  SamplePosition p;
  if (t.empty()) return p;
  const size_t after = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), x) - t.begin());
  p.hi = std::min(after, t.size() - 1);
  p.lo = p.hi == 0 ? 0 : p.hi - 1;
  p.nearest = nearest_sample(t, x);
  p.outside = x < t.front() - kTimeEps || x > t.back() + kTimeEps;
  if (std::abs(t[p.nearest] - x) <= kTimeEps) {
    p.kind = SamplePosition::Kind::kOnSample;
  } else if (!p.outside && p.lo != p.hi && valid[p.lo] && valid[p.hi] && t[p.hi] - t[p.lo] <= max_gap_s + kTimeEps) {
    p.kind = SamplePosition::Kind::kBetween;
    p.a = (x - t[p.lo]) / (t[p.hi] - t[p.lo]);
  }
  return p;
}

ValueStream resample_values(const ValueStream& s, const std::vector<double>& targets, double max_gap_s) {
  ValueStream out;
  out.channels = s.channels;
  for (double x : targets) {
    out.t.push_back(x);
    const SamplePosition p = locate_sample(s.t, s.valid, x, max_gap_s);
    if (s.t.empty()) {
      out.values.emplace_back(s.channels.size(), 0.0);
      out.valid.push_back(false);
    } else if (p.kind == SamplePosition::Kind::kBetween) {
      std::vector<double> v(s.channels.size());
      for (size_t c = 0; c < v.size(); ++c) v[c] = (1 - p.a) * s.values[p.lo][c] + p.a * s.values[p.hi][c];
      out.values.push_back(std::move(v));
      out.valid.push_back(true);
    } else {  // on a sample: taken as it is; neither: the nearest, invalid
      out.values.push_back(s.values[p.nearest]);
      out.valid.push_back(p.kind == SamplePosition::Kind::kOnSample && s.valid[p.nearest]);
    }
  }
  return out;
}

}  // namespace egom2p
