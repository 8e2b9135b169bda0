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

ValueStream resample_values(const ValueStream& s, const std::vector<double>& targets, double max_gap_s) {
  ValueStream out;
  out.channels = s.channels;
  const auto& t = s.t;
  for (double x : targets) {
    out.t.push_back(x);
    if (t.empty()) {
      out.values.emplace_back(s.channels.size(), 0.0);
      out.valid.push_back(false);
      continue;
    }
    const auto after = std::upper_bound(t.begin(), t.end(), x);
    const size_t hi = std::min(static_cast<size_t>(after - t.begin()), t.size() - 1);
    const size_t lo = hi == 0 ? 0 : hi - 1;
    const size_t nearest = std::abs(t[lo] - x) <= std::abs(t[hi] - x) ? lo : hi;
    const bool inside = x >= t.front() - kTimeEps && x <= t.back() + kTimeEps;
    if (std::abs(t[nearest] - x) <= kTimeEps) {  // on a sample: taken as it is
      out.values.push_back(s.values[nearest]);
      out.valid.push_back(s.valid[nearest]);
    } else if (inside && lo != hi && s.valid[lo] && s.valid[hi] && t[hi] - t[lo] <= max_gap_s + kTimeEps) {
      const double a = (x - t[lo]) / (t[hi] - t[lo]);
      std::vector<double> v(s.channels.size());
      for (size_t c = 0; c < v.size(); ++c) v[c] = (1 - a) * s.values[lo][c] + a * s.values[hi][c];
      out.values.push_back(std::move(v));
      out.valid.push_back(true);
    } else {
      out.values.push_back(s.values[nearest]);
      out.valid.push_back(false);
    }
  }
  return out;
}

}  // namespace egom2p
