#pragma once
// The attention of every egom2p network (the EgoM2P transformer, the video tokenizer, NVIDIA's
// Cosmos DV network): scores q k^T / sqrt(d) in fp32 also under bf16 autocast, an additive mask,
// an fp32 softmax, and the weighted sum of the values in the values' dtype. The networks differ
// only in their projections (which their checkpoints fix); the attention itself is this one.

#include <ATen/Tensor.h>

#include <cstdint>

namespace egom2p::models {

/// Which keys each query may attend to: `bias` [B or 1, Nq, Nk] is 0 where allowed and -inf
/// elsewhere, except in rows with nothing allowed, which are 0 and switched off by `keep`
/// [B, Nq, 1] (1 / 0): such a query attends to nothing, and neither its softmax nor its gradient
/// ever sees a NaN (an all -inf softmax row is NaN, and so is its backward). Both are undefined
/// when every key is allowed everywhere (no masking work); `keep` alone when every row allows
/// something (a causal mask).
struct AttentionMask {
  at::Tensor bias, keep;
};

/// The mask of `allowed` [B, Nq, Nk] (bool).
AttentionMask attention_mask(const at::Tensor& allowed);

/// Query i attends to keys 0..i, of n.
AttentionMask causal_attention_mask(int64_t n);

/// Where the scores q k^T are scaled by 1 / sqrt(d): after their cast to fp32 (the EgoM2P
/// transformer, Cosmos), or before it, in the matmul's dtype (bf16 under autocast), as egom2p's
/// own video tokenizer was trained and its checkpoints expect.
enum class ScoreScaling { kAfterFp32Cast, kBeforeFp32Cast };

/// softmax(q k^T / sqrt(dh) + mask.bias) * mask.keep, times v. q [S, heads, Nq, dh], k and v
/// [S, heads, Nk, dh], the mask broadcast over the heads; or single-head q [S, Nq, dh], k and v
/// [S, Nk, dh]. Without gradients the queries go through in blocks, so that the scores are never
/// held at once; each row is computed whole, so the result is the unblocked one.
at::Tensor scaled_dot_product_attention(const at::Tensor& q, const at::Tensor& k, const at::Tensor& v,
                                        const AttentionMask& mask, ScoreScaling scaling = ScoreScaling::kAfterFp32Cast);

/// A video [B, T, H, W, C] as single-head sequences: [B*T, H*W, C] (the pixels of each frame)
/// or, `temporal`, [B*H*W, T, C] (the frames of each pixel); and back, to the video's shape
/// with the sequences' channels.
at::Tensor video_sequences(const at::Tensor& x, bool temporal);
at::Tensor video_from_sequences(const at::Tensor& sequences, at::IntArrayRef video_shape, bool temporal);
/// The mask of those sequences for a video of `frames` frames: none, or causal when `temporal`.
AttentionMask video_attention_mask(int64_t frames, bool temporal);

/// Single-head attention within a video [B, T, H, W, C]: over the H*W pixels of each frame
/// (`temporal` false), or over the T frames of each pixel, causally (`temporal` true). q, k and
/// v are the projections of the video; returns the attended values, shaped as the video.
at::Tensor attend_within_video(const at::Tensor& q, const at::Tensor& k, const at::Tensor& v, bool temporal,
                               ScoreScaling scaling = ScoreScaling::kAfterFp32Cast);

}  // namespace egom2p::models
