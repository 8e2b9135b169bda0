#include "data/synth/render.h"

#include <cmath>

namespace egom2p::data::synth {

PinholeIntrinsics intrinsics_for(int64_t width, int64_t height, double hfov_deg) {
  const double f = 0.5 * static_cast<double>(width) / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  return {f, f, 0.5 * static_cast<double>(width) - 0.5, 0.5 * static_cast<double>(height) - 0.5, width, height};
}

Frame render(const Scene& scene, const Eigen::Matrix4d& world_from_cam, const PinholeIntrinsics& k) {
  const int w = static_cast<int>(k.width), h = static_cast<int>(k.height);
  Frame f;
  f.rgb.create(h, w, CV_8UC3);
  f.depth.create(h, w, CV_32FC1);
  f.object.create(h, w, CV_32SC1);
  const Eigen::Matrix3f r = world_from_cam.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f o = world_from_cam.topRightCorner<3, 1>().cast<float>();
  for (int y = 0; y < h; ++y) {
    auto* rgb = f.rgb.ptr<cv::Vec3b>(y);
    float* depth = f.depth.ptr<float>(y);
    int32_t* id = f.object.ptr<int32_t>(y);
    for (int x = 0; x < w; ++x) {
      // Camera ray with z = 1, so the hit's t is the z-depth.
      const Eigen::Vector3f cam(static_cast<float>((x - k.cx) / k.fx), static_cast<float>((y - k.cy) / k.fy), 1.0f);
      const Eigen::Vector3f dir = r * cam;
      const Hit hit = scene.intersect(o, dir);
      depth[x] = hit.object >= 0 ? hit.t : 0.0f;
      id[x] = hit.object;
      const Eigen::Vector3f c = scene.shade(hit, o, dir);
      for (int ch = 0; ch < 3; ++ch) {
        // Exposure curve (no hard clipping of lit walls), then sRGB-like gamma.
        const float exposed = 1.0f - std::exp(-1.6f * std::max(0.0f, c[ch]));
        const float srgb = std::pow(exposed, 1.0f / 2.2f);
        rgb[x][ch] = static_cast<uint8_t>(srgb * 255.0f + 0.5f);
      }
    }
  }
  return f;
}

}  // namespace egom2p::data::synth
