#pragma once
// The camera tokenizer's motion coding (modalities.cam.token_coding: motion): each frame's pose
// relative to the frame before it, in that frame's axes, instead of its pose relative to the
// clip's first frame (the paper's, `pose`).
//
// Why: a pose code says where the camera is after everything since the first frame, so a model
// that draws each token on its own draws each position from its own distribution of whole
// trajectories, and neighbouring positions of one draw jump between them (docs/results.md).
// A motion code says how the camera moves at that moment, which is what a short stretch of
// video shows; any sequence of motions integrates to one continuous trajectory.

#include "models/sequence_vqvae.h"

#include <ATen/ATen.h>

namespace egom2p::cam {

/// 6D rotations [..., 6] (the first two columns) -> rotation matrices [..., 3, 3] by
/// Gram-Schmidt, as geometry::rotation_from_6d, batched and differentiable.
at::Tensor rotation_from_6d(const at::Tensor& six);
/// Rotation matrices [..., 3, 3] -> their first two columns [..., 6].
at::Tensor rotation_to_6d(const at::Tensor& rotation);

/// Poses [B, T, 9] (6D rotation + translation, camera-to-world) <-> motions [B, T, 9]:
/// motion_i = rate * (nine(P_{i-1}^-1 P_i) - nine(I)) with P_{-1} = I, so motion_0 is the first
/// pose itself (zero for a trajectory relative to its first frame), and `rate` (the stream's FPS)
/// makes the entries per-second rates of the size of the poses' entries.
class MotionCoding final : public models::SignalCoding {
 public:
  explicit MotionCoding(double rate) : rate_(rate) {}
  at::Tensor to_coded(const at::Tensor& poses) const override;
  /// Integrates: P_i = P_{i-1} * Delta_i, each Delta's 6D made a true rotation first.
  at::Tensor from_coded(const at::Tensor& motions) const override;

 private:
  double rate_;
};

}  // namespace egom2p::cam
