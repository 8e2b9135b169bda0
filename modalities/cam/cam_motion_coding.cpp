#include "modalities/cam/cam_motion_coding.h"

#include "framework/runtime/error.h"

#include <fmt/format.h>

#include <vector>

namespace egom2p::cam {
namespace {

// nine(I): the identity's 6D (columns e_x, e_y) and a zero translation.
at::Tensor identity_nine(const at::Tensor& like) {
  at::Tensor nine = at::zeros({9}, like.options());
  nine[0] = 1;
  nine[4] = 1;
  return nine;
}

void check_nine(const at::Tensor& x, const char* what) {
  EGOM2P_CHECK(x.dim() == 3 && x.size(2) == 9 && x.size(1) >= 1, DataError,
               "cam motion coding: expected {} [B, T, 9], got [{}]", what, fmt::join(x.sizes(), ", "));
}

}  // namespace

at::Tensor rotation_from_6d(const at::Tensor& six) {
  const at::Tensor a1 = six.narrow(-1, 0, 3), a2 = six.narrow(-1, 3, 3);
  const at::Tensor b1 = a1 / a1.norm(2, -1, true).clamp_min(1e-12);
  const at::Tensor c2 = a2 - (b1 * a2).sum(-1, true) * b1;
  const at::Tensor b2 = c2 / c2.norm(2, -1, true).clamp_min(1e-12);
  return at::stack({b1, b2, at::linalg_cross(b1, b2, -1)}, -1);  // the columns
}

at::Tensor rotation_to_6d(const at::Tensor& rotation) {
  return at::cat({rotation.select(-1, 0), rotation.select(-1, 1)}, -1);
}

at::Tensor MotionCoding::to_coded(const at::Tensor& poses) const {
  check_nine(poses, "poses");
  const int64_t b = poses.size(0), n = poses.size(1);
  const at::Tensor r = rotation_from_6d(poses.narrow(-1, 0, 6));  // [B, T, 3, 3]
  const at::Tensor t = poses.narrow(-1, 6, 3);
  const at::Tensor eye = at::eye(3, poses.options()).expand({b, 1, 3, 3});
  const at::Tensor r_prev = at::cat({eye, r.narrow(1, 0, n - 1)}, 1);
  const at::Tensor t_prev = at::cat({at::zeros({b, 1, 3}, poses.options()), t.narrow(1, 0, n - 1)}, 1);
  const at::Tensor r_prev_t = r_prev.transpose(-1, -2);
  const at::Tensor dr = r_prev_t.matmul(r);
  const at::Tensor dt = r_prev_t.matmul((t - t_prev).unsqueeze(-1)).squeeze(-1);
  return (at::cat({rotation_to_6d(dr), dt}, -1) - identity_nine(poses)) * rate_;
}

at::Tensor MotionCoding::from_coded(const at::Tensor& motions) const {
  check_nine(motions, "motions");
  const at::Tensor nine = motions / rate_ + identity_nine(motions);
  const at::Tensor dr = rotation_from_6d(nine.narrow(-1, 0, 6));
  const at::Tensor dt = nine.narrow(-1, 6, 3);
  std::vector<at::Tensor> rs, ts;
  at::Tensor r = dr.select(1, 0), t = dt.select(1, 0);
  rs.push_back(r), ts.push_back(t);
  for (int64_t i = 1; i < motions.size(1); ++i) {
    t = t + r.matmul(dt.select(1, i).unsqueeze(-1)).squeeze(-1);
    r = r.matmul(dr.select(1, i));
    rs.push_back(r), ts.push_back(t);
  }
  return at::cat({rotation_to_6d(at::stack(rs, 1)), at::stack(ts, 1)}, -1);
}

}  // namespace egom2p::cam
