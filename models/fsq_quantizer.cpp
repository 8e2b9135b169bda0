#include "models/fsq_quantizer.h"

#include "framework/runtime/error.h"

#include <ATen/ATen.h>

namespace egom2p::models {

FsqQuantizerImpl::FsqQuantizerImpl(std::vector<int64_t> levels) : levels_(std::move(levels)) {
  EGOM2P_CHECK(!levels_.empty(), UsageError, "fsq: no levels");
  std::vector<int64_t> basis;
  std::vector<float> half_width;
  for (const int64_t l : levels_) {
    EGOM2P_CHECK(l >= 2, UsageError, "fsq: a level count must be at least 2, not {}", l);
    basis.push_back(codebook_size_);
    codebook_size_ *= l;
    half_width.push_back(static_cast<float>(l / 2));
  }
  // In float32 tensor ops, as the Cosmos quantizer computes them (the same roundings, so the same
  // ids at a level boundary). Slightly more than (L-1)/2 so that tanh's open range still reaches
  // the outer levels; even L: levels sit at half-integers before the shift.
  const at::Tensor l32 = at::tensor(levels_, at::kInt);
  const at::Tensor half_l = (l32 - 1) * (1 + 1e-3) / 2;
  const at::Tensor offset =
      at::where(l32.remainder(2) == 0, at::scalar_tensor(0.5), at::scalar_tensor(0.0)).to(at::kFloat);
  levels_t_ = register_buffer("levels", at::tensor(levels_, at::kLong));
  basis_ = register_buffer("basis", at::tensor(basis, at::kLong));
  half_width_ = register_buffer("half_width", at::tensor(half_width));
  half_l_ = register_buffer("half_l", half_l);
  offset_ = register_buffer("offset", offset);
  shift_ = register_buffer("shift", (offset / half_l).atanh());
}

at::Tensor FsqQuantizerImpl::bound(const at::Tensor& z) const { return at::tanh(z + shift_) * half_l_ - offset_; }

FsqQuantizerImpl::Output FsqQuantizerImpl::forward(const at::Tensor& z) const {
  EGOM2P_CHECK(z.dim() >= 1 && z.size(-1) == static_cast<int64_t>(levels_.size()), DataError,
               "fsq: expected [..., {}] latents", levels_.size());
  const at::Tensor b = bound(z.to(at::kFloat));
  const at::Tensor q = b + (at::round(b) - b).detach();  // round half to even, straight-through
  Output out;
  out.codes = q / half_width_;
  out.indices = indices_of(out.codes.detach());
  return out;
}

at::Tensor FsqQuantizerImpl::indices_of(const at::Tensor& codes) const {
  const at::Tensor digits = at::round(codes * half_width_ + half_width_).to(at::kLong);
  return (digits * basis_).sum(-1);
}

at::Tensor FsqQuantizerImpl::codes_of(const at::Tensor& indices) const {
  EGOM2P_CHECK(
      indices.numel() == 0 || (indices.min().item<int64_t>() >= 0 && indices.max().item<int64_t>() < codebook_size_),
      DataError, "fsq: token outside [0, {})", codebook_size_);
  const at::Tensor digits = indices.unsqueeze(-1).div(basis_, "floor").remainder(levels_t_);
  return (digits.to(at::kFloat) - half_width_) / half_width_;
}

}  // namespace egom2p::models
