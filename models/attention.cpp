#include "models/attention.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace egom2p::models {

AttentionMask attention_mask(const at::Tensor& allowed) {
  if (allowed.numel() > 0 && allowed.all().item<bool>()) return {};  // nothing masked: no [B, Nq, Nk] work
  const at::Tensor any = allowed.any(-1, /*keepdim=*/true);
  const at::Tensor blocked = allowed.logical_not() & any;  // rows with nothing allowed stay 0
  return {at::zeros(allowed.sizes(), at::kFloat).masked_fill_(blocked, -std::numeric_limits<float>::infinity()),
          any.to(at::kFloat)};
}

AttentionMask causal_attention_mask(int64_t n) {
  const at::Tensor future = torch::ones({1, n, n}, torch::kBool).triu(1);
  return {at::zeros({1, n, n}, at::kFloat).masked_fill_(future, -std::numeric_limits<float>::infinity()), {}};
}

namespace {
// Without gradients, queries go through the softmax in blocks of at most this many score
// entries (64 MB of fp32): the scores of a 5120-token input (1.3 GB a layer at base size) or
// of a 32 x 32 latent's frames are never held at once.
constexpr int64_t kInferenceScoreBlock = int64_t{16} << 20;

at::Tensor scores_of(const at::Tensor& q, const at::Tensor& k, ScoreScaling scaling) {
  const double root = std::sqrt(static_cast<double>(q.size(-1)));
  const at::Tensor products = at::matmul(q, k.transpose(-2, -1));
  if (scaling == ScoreScaling::kBeforeFp32Cast) return (products / root).to(at::kFloat);
  return products.to(at::kFloat) * (1.0 / root);
}

// The mask over q's leading dimensions: [B, Nq, Nk] as it is for [B, Nq, d] queries, over
// the heads for [B, heads, Nq, d] ones.
at::Tensor over_heads(const at::Tensor& m, const at::Tensor& q) { return q.dim() == 4 ? m.unsqueeze(1) : m; }

at::Tensor attend(const at::Tensor& q, const at::Tensor& k, const at::Tensor& v, const AttentionMask& mask,
                  ScoreScaling scaling) {
  at::Tensor scores = scores_of(q, k, scaling);
  if (mask.bias.defined()) scores = scores + over_heads(mask.bias, q);
  at::Tensor weights = at::softmax(scores, -1);
  if (mask.keep.defined()) weights = weights * over_heads(mask.keep, q);
  return at::matmul(weights.to(v.scalar_type()), v);
}

AttentionMask query_rows(const AttentionMask& mask, int64_t first, int64_t n) {
  AttentionMask rows;
  if (mask.bias.defined()) rows.bias = mask.bias.narrow(1, first, n);
  if (mask.keep.defined()) rows.keep = mask.keep.narrow(1, first, n);
  return rows;
}
}  // namespace

at::Tensor scaled_dot_product_attention(const at::Tensor& q, const at::Tensor& k, const at::Tensor& v,
                                        const AttentionMask& mask, ScoreScaling scaling) {
  const int64_t row_dim = q.dim() - 2, nq = q.size(row_dim);
  const int64_t per_row = std::max<int64_t>(1, q.numel() / std::max<int64_t>(1, nq * q.size(-1)) * k.size(-2));
  const int64_t rows = std::max<int64_t>(1, kInferenceScoreBlock / per_row);
  if (at::GradMode::is_enabled() || rows >= nq) return attend(q, k, v, mask, scaling);
  std::vector<at::Tensor> blocks;
  for (int64_t r = 0; r < nq; r += rows) {
    const int64_t n = std::min(rows, nq - r);
    blocks.push_back(attend(q.narrow(row_dim, r, n), k, v, query_rows(mask, r, n), scaling));
  }
  return at::cat(blocks, row_dim);
}

at::Tensor video_sequences(const at::Tensor& x, bool temporal) {
  const int64_t b = x.size(0), t = x.size(1), h = x.size(2), w = x.size(3), c = x.size(4);
  return temporal ? x.permute({0, 2, 3, 1, 4}).reshape({b * h * w, t, c}) : x.reshape({b * t, h * w, c});
}

at::Tensor video_from_sequences(const at::Tensor& seq, at::IntArrayRef video, bool temporal) {
  const int64_t b = video[0], t = video[1], h = video[2], w = video[3], c = seq.size(-1);
  return temporal ? seq.view({b, h, w, t, c}).permute({0, 3, 1, 2, 4}) : seq.view({b, t, h, w, c});
}

AttentionMask video_attention_mask(int64_t frames, bool temporal) {
  return temporal ? causal_attention_mask(frames) : AttentionMask{};
}

at::Tensor attend_within_video(const at::Tensor& q, const at::Tensor& k, const at::Tensor& v, bool temporal,
                               ScoreScaling scaling) {
  const at::Tensor out =
      scaled_dot_product_attention(video_sequences(q, temporal), video_sequences(k, temporal),
                                   video_sequences(v, temporal), video_attention_mask(q.size(1), temporal), scaling);
  return video_from_sequences(out, q.sizes(), temporal);
}

}  // namespace egom2p::models
