#include "data/report_plots.h"

#include "framework/runtime/error.h"

#include <opencv2/imgproc.hpp>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace egom2p::data {
namespace {

std::string tick_label(double v) {
  if (v == 0) return "0";
  const double a = std::abs(v);
  return a >= 1e4 || a < 1e-2 ? fmt::format("{:.1e}", v) : fmt::format("{:.3g}", v);
}

/// Round tick positions covering [lo, hi] (about n of them).
std::vector<double> ticks(double lo, double hi, int n) {
  const double raw = (hi - lo) / std::max(1, n);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> out;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) out.push_back(t);
  return out;
}

}  // namespace

cv::Scalar plot_colour(size_t i) {
  static const cv::Scalar palette[] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
                                       {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127}};
  return palette[i % (sizeof(palette) / sizeof(palette[0]))];
}

cv::Mat line_plot(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series)
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
        y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
      }
  EGOM2P_CHECK(std::isfinite(x0), DataError, "plot '{}': no finite points to draw", o.title);
  auto pad = [](double& lo, double& hi) {
    const double span = hi - lo > 0 ? hi - lo : std::max(1e-6, std::abs(hi) * 0.1 + 1e-6);
    lo -= 0.05 * span, hi += 0.05 * span;
  };
  pad(x0, x1), pad(y0, y1);
  const cv::Rect area(70, 36, o.width - 70 - 20, o.height - 36 - 50);
  if (o.equal_axes) {  // grow the tighter axis so one unit is as long on both
    const double sx = (x1 - x0) / area.width, sy = (y1 - y0) / area.height, s = std::max(sx, sy);
    const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    x0 = cx - s * area.width / 2, x1 = cx + s * area.width / 2;
    y0 = cy - s * area.height / 2, y1 = cy + s * area.height / 2;
  }
  auto px = [&](double x, double y) {
    return cv::Point(area.x + static_cast<int>(std::lround((x - x0) / (x1 - x0) * area.width)),
                     area.y + area.height - static_cast<int>(std::lround((y - y0) / (y1 - y0) * area.height)));
  };
  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar grid(225, 225, 225), ink(40, 40, 40);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (double t : ticks(x0, x1, 6)) {
    const cv::Point p = px(t, y0);
    cv::line(img, {p.x, area.y}, {p.x, area.y + area.height}, grid, 1);
    cv::putText(img, tick_label(t), {p.x - 14, area.y + area.height + 16}, font, 0.38, ink, 1, cv::LINE_AA);
  }
  for (double t : ticks(y0, y1, 5)) {
    const cv::Point p = px(x0, t);
    cv::line(img, {area.x, p.y}, {area.x + area.width, p.y}, grid, 1);
    cv::putText(img, tick_label(t), {4, p.y + 4}, font, 0.38, ink, 1, cv::LINE_AA);
  }
  cv::rectangle(img, area, ink, 1);
  cv::putText(img, o.title, {area.x, 24}, font, 0.55, ink, 1, cv::LINE_AA);
  cv::putText(img, o.x_label, {area.x + area.width / 2 - 30, o.height - 12}, font, 0.45, ink, 1, cv::LINE_AA);
  cv::putText(img, o.y_label, {4, area.y - 8}, font, 0.4, ink, 1, cv::LINE_AA);
  cv::Mat clip = img(area);
  for (size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    // A non-finite point is a gap: the line is drawn in pieces between gaps.
    std::vector<std::vector<cv::Point>> pieces(1);
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
        pieces.back().push_back(px(s.x[i], s.y[i]) - area.tl());
      else if (!pieces.back().empty())
        pieces.emplace_back();
    }
    if (pieces.front().empty()) continue;
    for (const auto& line : pieces) {
      if (line.empty()) continue;
      cv::polylines(clip, line, false, s.colour, 2, cv::LINE_AA);
      if (o.markers)
        for (const auto& p : line) cv::circle(clip, p, 2, s.colour, cv::FILLED, cv::LINE_AA);
    }
    const int ly = area.y + 14 + static_cast<int>(k) * 16;
    cv::line(img, {area.x + area.width - 150, ly - 4}, {area.x + area.width - 130, ly - 4}, s.colour, 3);
    cv::putText(img, s.name, {area.x + area.width - 124, ly}, font, 0.4, ink, 1, cv::LINE_AA);
  }
  return img;
}

cv::Mat render_point_cloud(const std::vector<ColouredPoint>& points, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(250, 250, 250));
  if (points.empty()) return img;
  // Centre and spread of the cloud (medians: robust to a few far points).
  auto median = [&](auto get) {
    std::vector<float> v;
    v.reserve(points.size());
    for (const auto& p : points) v.push_back(get(p));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return static_cast<double>(v[v.size() / 2]);
  };
  const double cx = median([](const ColouredPoint& p) { return p.x; });
  const double cy = median([](const ColouredPoint& p) { return p.y; });
  const double cz = median([](const ColouredPoint& p) { return p.z; });
  // A viewpoint behind the first camera and raised (-y is up in OpenCV), tilted 25 deg down.
  const double dist = std::max(0.5, cz) * 1.2, tilt = 25.0 * M_PI / 180.0;
  const double ex = cx, ey = cy - dist * std::sin(tilt), ez = cz - dist * std::cos(tilt);
  const double f = 0.6 * width;
  std::vector<std::pair<double, cv::Point>> proj;
  std::vector<cv::Scalar> colour;
  std::vector<size_t> order;
  for (const auto& p : points) {
    const double dx = p.x - ex, dy = p.y - ey, dz = p.z - ez;
    // Rotate about x by the tilt so the view looks down at the centre.
    const double y = std::cos(tilt) * dy - std::sin(tilt) * dz, z = std::sin(tilt) * dy + std::cos(tilt) * dz;
    if (z <= 1e-3) continue;
    proj.push_back({z, cv::Point(static_cast<int>(width / 2 + f * dx / z), static_cast<int>(height / 2 + f * y / z))});
    colour.emplace_back(p.r, p.g, p.b);
  }
  order.resize(proj.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return proj[a].first > proj[b].first; });
  const int radius = proj.size() > 200000 ? 1 : 2;
  for (size_t i : order) cv::circle(img, proj[i].second, radius, colour[i], cv::FILLED);
  return img;
}

}  // namespace egom2p::data
