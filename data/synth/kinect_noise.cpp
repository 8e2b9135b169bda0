#include "data/synth/kinect_noise.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>

namespace egom2p::data::synth {

cv::Mat kinect_noise(const cv::Mat& depth, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> gauss(0, 1);
  std::uniform_real_distribution<float> u(0, 1);
  cv::Mat out = depth.clone();
  cv::Mat lo, hi;
  cv::erode(depth, lo, cv::Mat());
  cv::dilate(depth, hi, cv::Mat());
  for (int y = 0; y < out.rows; ++y) {
    float* d = out.ptr<float>(y);
    const float* a = lo.ptr<float>(y);
    const float* b = hi.ptr<float>(y);
    for (int x = 0; x < out.cols; ++x) {
      const float z = d[x];
      if (z < 0.5f || z > 4.5f) {  // out of the sensor's range
        d[x] = 0;
        continue;
      }
      if (b[x] - a[x] > 0.08f * z && u(rng) < 0.6f) {  // shadows and flying pixels at edges
        d[x] = 0;
        continue;
      }
      if (u(rng) < 0.01f) {  // speckle
        d[x] = 0;
        continue;
      }
      const float sigma = 0.0012f + 0.0019f * (z - 0.4f) * (z - 0.4f);
      const float noisy = z + sigma * gauss(rng);
      const float step = 2.85e-3f * noisy * noisy;  // 1/8-pixel disparity steps
      d[x] = std::round(noisy / step) * step;
    }
  }
  const int blobs = 1 + static_cast<int>(rng() % 3);
  for (int k = 0; k < blobs; ++k) {
    const cv::Point c(static_cast<int>(rng() % static_cast<uint64_t>(out.cols)),
                      static_cast<int>(rng() % static_cast<uint64_t>(out.rows)));
    cv::circle(out, c, 1 + static_cast<int>(rng() % 3), 0.0, -1);
  }
  return out;
}

}  // namespace egom2p::data::synth
