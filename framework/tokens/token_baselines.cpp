#include "framework/tokens/token_baselines.h"

#include <torch/torch.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

#include "framework/runtime/error.h"
#include "framework/tokens/sample_stream.h"

namespace egom2p {
namespace {

// Per modality, the counted clips' tokens as rows [clips, tokens per clip] ([0, tokens] when
// no counted clip has the modality).
std::vector<at::Tensor> token_rows(const TokenSource& source, const std::vector<TokenLayout>& layouts,
                                   int64_t max_clips) {
  std::vector<std::vector<at::Tensor>> rows(layouts.size());
  const std::vector<int64_t> sizes = source.dataset_sizes();
  for (size_t d = 0; d < sizes.size(); ++d)
    for (int64_t i = 0, n = std::min(sizes[d], max_clips); i < n; ++i) {
      const std::vector<at::Tensor> t = source.tokens(static_cast<int64_t>(d), i * sizes[d] / n);
      for (size_t m = 0; m < layouts.size(); ++m)
        if (t[m].defined()) rows[m].push_back(t[m].to(at::kLong).reshape({-1}));
    }
  std::vector<at::Tensor> out;
  for (size_t m = 0; m < layouts.size(); ++m)
    out.push_back(rows[m].empty() ? at::empty({0, layouts[m].num_tokens()}, at::kLong) : at::stack(rows[m]));
  return out;
}

// Each token as the key position * codebook_size + code: a dense [positions, codes] table would
// be 5120 x 64000 at the paper's size.
at::Tensor cell_keys(const at::Tensor& rows, int64_t codebook_size) {
  return (at::arange(rows.size(1), at::kLong) * codebook_size + rows).reshape({-1});
}

}  // namespace

struct TokenPriors::Counts {
  int64_t codebook_size = 0, positions = 0;
  at::Tensor cells, cell_counts;  // the sorted (position, code) keys seen in training, and their counts
  at::Tensor unigram;             // [codebook_size] add-one smoothed code frequencies
  at::Tensor position_counts;     // [positions] tokens counted at each position
};

TokenPriors::TokenPriors(const TokenSource& train, const std::vector<TokenLayout>& layouts, int64_t max_clips) {
  const std::vector<at::Tensor> rows = token_rows(train, layouts, max_clips);
  auto counts = std::make_shared<std::vector<Counts>>(layouts.size());
  for (size_t m = 0; m < layouts.size(); ++m) {
    Counts& c = (*counts)[m];
    c.codebook_size = layouts[m].codebook_size, c.positions = layouts[m].num_tokens();
    if (rows[m].size(0) == 0) continue;
    const int64_t v = c.codebook_size;
    const auto [cells, inverse, cell_counts] = at::_unique2(cell_keys(rows[m], v), /*sorted=*/true,
                                                            /*return_inverse=*/false, /*return_counts=*/true);
    c.cells = cells, c.cell_counts = cell_counts.to(at::kDouble);
    const at::Tensor code_counts = at::zeros({v}, at::kDouble).index_add_(0, cells.remainder(v), c.cell_counts);
    c.unigram = (code_counts + 1.0) / (code_counts.sum() + static_cast<double>(v));
    c.position_counts = at::zeros({c.positions}, at::kDouble).index_add_(0, cells.div(v, "floor"), c.cell_counts);
  }
  counts_ = std::move(counts);
}

TokenBaseline TokenPriors::cross_entropy(size_t m, const at::Tensor& tokens) const {
  const Counts& c = counts_->at(m);
  EGOM2P_CHECK(tokens.dim() >= 1 && tokens.size(-1) == c.positions, UsageError,
               "token priors: modality {} has {} tokens per clip, got tokens of shape [{}]", m, c.positions,
               fmt::join(tokens.sizes(), ", "));
  if (!c.cells.defined() || tokens.numel() == 0) return {};
  const int64_t v = c.codebook_size;
  const double vd = static_cast<double>(v);
  const at::Tensor keys = cell_keys(tokens.to(at::kLong).reshape({-1, c.positions}), v);
  // The training count of each token's (position, code) cell, 0 where there is none.
  const at::Tensor at_cell = at::searchsorted(c.cells, keys).clamp_max(c.cells.numel() - 1);
  const at::Tensor cell_count = at::where(c.cells.index_select(0, at_cell).eq(keys),
                                          c.cell_counts.index_select(0, at_cell), at::zeros({}, at::kDouble));
  const at::Tensor code_p = c.unigram.index_select(0, keys.remainder(v));
  const at::Tensor position_p =
      (cell_count + vd * code_p) / (c.position_counts.index_select(0, keys.div(v, "floor")) + vd);
  return {-code_p.log().mean().item<double>(), -position_p.log().mean().item<double>()};
}

std::vector<TokenBaseline> token_baselines(const TokenSource& train, const TokenSource& val,
                                           const std::vector<TokenLayout>& layouts, int64_t max_clips) {
  const TokenPriors priors(train, layouts, max_clips);
  const std::vector<at::Tensor> rows = token_rows(val, layouts, max_clips);
  std::vector<TokenBaseline> out;
  for (size_t m = 0; m < layouts.size(); ++m) out.push_back(priors.cross_entropy(m, rows[m]));
  return out;
}

}  // namespace egom2p
