#include "data/clip_streams.h"

#include "framework/runtime/error.h"

#include <Eigen/Dense>

namespace egom2p::data {

const std::vector<std::string>& gaze_csv_columns() {
  static const std::vector<std::string> names{"x", "y"};
  return names;
}

const std::vector<std::string>& cam_csv_columns() {
  static const std::vector<std::string> names{"r00", "r01", "r02", "tx",  "r10", "r11",
                                              "r12", "ty",  "r20", "r21", "r22", "tz"};
  return names;
}

StreamTable cam_table(const std::vector<double>& t, const std::vector<Eigen::Matrix4d>& poses) {
  EGOM2P_CHECK(t.size() == poses.size(), DataError, "cam_table: {} times for {} poses", t.size(), poses.size());
  StreamTable table;
  table.columns = cam_csv_columns();
  table.t = t;
  for (const Eigen::Matrix4d& p : poses) {
    std::vector<double> row;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) row.push_back(p(r, c));
    table.rows.push_back(row);
  }
  return table;
}

std::vector<Eigen::Matrix4d> cam_poses(const StreamTable& table, const std::string& where) {
  std::vector<Eigen::Matrix4d> poses;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) p(r, c) = table.rows[i][static_cast<size_t>(r * 4 + c)];
    const Eigen::Matrix3d rot = p.topLeftCorner<3, 3>();
    const double error = (rot.transpose() * rot - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    EGOM2P_CHECK(error < 1e-4 && rot.determinant() > 0, DataError,
                 "{}: row {} (t = {}): not a rotation (|R^T R - I| = {:.2g}, det {:.4f})", where, i, table.t[i], error,
                 rot.determinant());
    if (i == 0)
      EGOM2P_CHECK((p - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff() < 1e-6, DataError,
                   "{}: row 0 must be the identity (poses are relative to the clip's first sample)", where);
    poses.push_back(p);
  }
  return poses;
}

}  // namespace egom2p::data
