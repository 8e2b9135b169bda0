#pragma once
// The report's pictures, drawn with OpenCV (no plotting library): line charts (training curves,
// top-down trajectories) and a point-cloud rendering. Images are RGB8.

#include "data/reconstruction.h"

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

namespace egom2p::data {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;  // same length; non-finite points are skipped
  cv::Scalar colour;         // RGB
};

struct PlotOptions {
  std::string title, x_label, y_label;
  int width = 640, height = 400;
  bool equal_axes = false;  // same scale on x and y (trajectories)
  bool markers = false;     // a dot at each point besides the line
};

/// Axes with tick labels, one polyline per series, a legend. DataError when no series has points.
cv::Mat line_plot(const std::vector<PlotSeries>& series, const PlotOptions& options);

/// The i-th of a fixed palette of distinguishable colours (RGB).
cv::Scalar plot_colour(size_t i);

/// Points rendered from a virtual pinhole camera placed behind and above the cloud's centre
/// (looking along +z, OpenCV axes), far points first so near ones cover them.
cv::Mat render_point_cloud(const std::vector<ColouredPoint>& points, int width = 640, int height = 480);

}  // namespace egom2p::data
