#include "data/reconstruction.h"

#include "framework/io/atomic_write.h"
#include "framework/runtime/error.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <fstream>

namespace egom2p::data {

std::vector<ColouredPoint> backproject(const cv::Mat& depth_m, const cv::Mat& rgb, const PinholeIntrinsics& k,
                                       const Eigen::Matrix4d& world_from_cam, int stride) {
  EGOM2P_CHECK(depth_m.type() == CV_32FC1, DataError, "backproject: depth must be CV_32FC1 metres");
  EGOM2P_CHECK(rgb.empty() || (rgb.type() == CV_8UC3 && rgb.size() == depth_m.size()), DataError,
               "backproject: the colour frame must be RGB8 of the depth's size");
  EGOM2P_CHECK(k.fx > 0 && k.fy > 0 && stride >= 1, DataError, "backproject: intrinsics fx {} fy {}, stride {}", k.fx,
               k.fy, stride);
  // Intrinsics of another resolution scale with it (pixel centres at integers: c' = (c + 0.5) s - 0.5).
  const double sx = k.width > 0 ? static_cast<double>(depth_m.cols) / static_cast<double>(k.width) : 1.0;
  const double sy = k.height > 0 ? static_cast<double>(depth_m.rows) / static_cast<double>(k.height) : 1.0;
  const double fx = k.fx * sx, fy = k.fy * sy, cx = (k.cx + 0.5) * sx - 0.5, cy = (k.cy + 0.5) * sy - 0.5;
  const Eigen::Matrix3d r = world_from_cam.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = world_from_cam.topRightCorner<3, 1>();
  std::vector<ColouredPoint> out;
  for (int v = 0; v < depth_m.rows; v += stride)
    for (int u = 0; u < depth_m.cols; u += stride) {
      const float z = depth_m.at<float>(v, u);
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d cam((u - cx) / fx * z, (v - cy) / fy * z, z);
      const Eigen::Vector3d w = r * cam + t;
      ColouredPoint p{static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z()), 160, 160, 160};
      if (!rgb.empty()) {
        const cv::Vec3b c = rgb.at<cv::Vec3b>(v, u);
        p.r = c[0], p.g = c[1], p.b = c[2];
      }
      out.push_back(p);
    }
  return out;
}

void write_ply(const std::string& path, const std::vector<ColouredPoint>& points) {
  std::string data = fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment egom2p reconstruct\nelement vertex {}\nproperty float x\n"
      "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
      points.size());
  const size_t header = data.size();
  data.resize(header + points.size() * 15);
  char* p = data.data() + header;
  for (const ColouredPoint& q : points) {  // x86 is little-endian, as the header says
    std::memcpy(p, &q.x, 4), std::memcpy(p + 4, &q.y, 4), std::memcpy(p + 8, &q.z, 4);
    p[12] = static_cast<char>(q.r), p[13] = static_cast<char>(q.g), p[14] = static_cast<char>(q.b);
    p += 15;
  }
  write_file_atomic(path, data);
}

std::vector<ColouredPoint> read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EGOM2P_CHECK(in, IoError, "{}: cannot open the point cloud", path);
  std::string line, header;
  int64_t vertices = -1;
  while (std::getline(in, line) && line != "end_header") {
    header += line + "\n";
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoll(line.substr(15));
  }
  EGOM2P_CHECK(line == "end_header" && vertices >= 0 && header.rfind("ply\n", 0) == 0 &&
                   header.find("format binary_little_endian 1.0") != std::string::npos &&
                   header.find("property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty "
                               "uchar green\nproperty uchar blue\n") != std::string::npos,
               DataError, "{}: not a binary PLY of x y z float + red green blue uchar vertices (as reconstruct writes)",
               path);
  std::vector<ColouredPoint> points(static_cast<size_t>(vertices));
  std::vector<char> buf(15);
  for (auto& q : points) {
    in.read(buf.data(), 15);
    EGOM2P_CHECK(in.gcount() == 15, DataError, "{}: ends before its {} vertices", path, vertices);
    std::memcpy(&q.x, buf.data(), 4), std::memcpy(&q.y, buf.data() + 4, 4), std::memcpy(&q.z, buf.data() + 8, 4);
    q.r = static_cast<uint8_t>(buf[12]), q.g = static_cast<uint8_t>(buf[13]), q.b = static_cast<uint8_t>(buf[14]);
  }
  return points;
}

}  // namespace egom2p::data
