#include "framework/token_baselines.h"

#include <torch/torch.h>

#include <algorithm>

#include "framework/sample_stream.h"

namespace egom2p {
namespace {

// Per modality, every counted token as the key position * codebook_size + code: a dense
// [positions, codes] table would be 5120 x 64000 at the paper's size.
std::vector<at::Tensor> token_keys(const TokenSource& source, const std::vector<TokenLayout>& layouts,
                                   int64_t max_clips) {
  std::vector<std::vector<at::Tensor>> keys(layouts.size());
  const std::vector<int64_t> sizes = source.dataset_sizes();
  for (size_t d = 0; d < sizes.size(); ++d)
    for (int64_t i = 0, n = std::min(sizes[d], max_clips); i < n; ++i) {
      const std::vector<at::Tensor> t = source.tokens(static_cast<int64_t>(d), i * sizes[d] / n);
      for (size_t m = 0; m < layouts.size(); ++m)
        if (t[m].defined())
          keys[m].push_back(at::arange(t[m].numel(), at::kLong) * layouts[m].codebook_size + t[m].to(at::kLong));
    }
  std::vector<at::Tensor> out;
  for (auto& k : keys) out.push_back(k.empty() ? at::empty({0}, at::kLong) : at::cat(k));
  return out;
}

}  // namespace

std::vector<TokenBaseline> token_baselines(const TokenSource& train, const TokenSource& val,
                                           const std::vector<TokenLayout>& layouts, int64_t max_clips) {
  const std::vector<at::Tensor> kt = token_keys(train, layouts, max_clips), kv = token_keys(val, layouts, max_clips);
  std::vector<TokenBaseline> out(layouts.size());
  for (size_t m = 0; m < layouts.size(); ++m) {
    if (kv[m].numel() == 0 || kt[m].numel() == 0) continue;
    const int64_t v = layouts[m].codebook_size;
    const double vd = static_cast<double>(v);
    const auto [cells, inverse, cell_counts] = at::_unique2(kt[m], /*sorted=*/true, /*return_inverse=*/false,
                                                            /*return_counts=*/true);
    const at::Tensor counts = cell_counts.to(at::kDouble);
    const at::Tensor code_counts = at::zeros({v}, at::kDouble).index_add_(0, cells.remainder(v), counts);
    const at::Tensor position_counts =
        at::zeros({layouts[m].num_tokens()}, at::kDouble).index_add_(0, cells.div(v, "floor"), counts);
    const at::Tensor unigram = (code_counts + 1.0) / (code_counts.sum() + vd);
    // The training count of each validation token's (position, code) cell, 0 where there is none.
    const at::Tensor at_cell = at::searchsorted(cells, kv[m]).clamp_max(cells.numel() - 1);
    const at::Tensor cell_count =
        at::where(cells.index_select(0, at_cell).eq(kv[m]), counts.index_select(0, at_cell), at::zeros({}, at::kDouble));
    const at::Tensor code_p = unigram.index_select(0, kv[m].remainder(v));
    const at::Tensor position_p =
        (cell_count + vd * code_p) / (position_counts.index_select(0, kv[m].div(v, "floor")) + vd);
    out[m] = {-code_p.log().mean().item<double>(), -position_p.log().mean().item<double>()};
  }
  return out;
}

}  // namespace egom2p
