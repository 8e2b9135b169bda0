#pragma once
// Haar wavelet patching of video (design.md §5.2; the Cosmos tokenizer's Patcher3D / UnPatcher3D):
// frame 0 is repeated so that the first latent frame sees only frame 0 (causality), then each
// level splits T, H and W into low and high Haar bands (8 bands, band-major channels). Two
// levels (patch 4): B x 3 x T x H x W -> B x 192 x (T+3)/4 x H/4 x W/4. Orthonormal up to the
// fixed 1/(2 sqrt 2) rescale per level, so the inverse is exact.

#include <ATen/core/Tensor.h>

#include <cstdint>

namespace egom2p::models {

/// Frames after `levels` levels of patching T input frames: T + 2^levels - 1, halved (rounding
/// up) per level.
int64_t haar_frames(int64_t frames, int64_t levels);

/// x: [B, C, T, H, W], H and W divisible by 2^levels -> [B, C * 8^levels, haar_frames(T), H / 2^levels, W / 2^levels].
at::Tensor haar_patch(const at::Tensor& x, int64_t levels);

/// The inverse: [B, C * 8^levels, t, h, w] -> [B, C, t * 2^levels - (2^levels - 1), h * 2^levels, w * 2^levels];
/// the caller trims to its T (an odd intermediate length adds one reflected frame).
at::Tensor haar_unpatch(const at::Tensor& x, int64_t levels);

}  // namespace egom2p::models
