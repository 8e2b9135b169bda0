#include "models/modality_bases.h"

#include "models/sincos_posemb.h"

#include <ATen/core/Tensor.h>

namespace egom2p::models {

void VideoModalityBase::set_profile(Profile profile) {
  format_ = VideoFormat{};
  const int64_t side = profile == Profile::kTiny ? 64 : 256;
  format_.height = side;
  format_.width = side;
  tokenizer_ = VideoTokenizerConfig::for_profile(profile);
}

void VideoModalityBase::visit_config(ConfigVisitor& v) {
  format_.visit(v);
  v.section("tokenizer", tokenizer_);
  if (!v.reading()) return;
  const int64_t s = tokenizer_.spatial_compression;
  for (const int64_t side : {format_.height, format_.width}) {
    const int64_t padded = (side + 15) / 16 * 16;
    if (padded % s != 0)
      v.fail("tokenizer", fmt::format("spatial_compression {} does not divide the padded frame "
                                      "side {} (sides are padded to multiples of 16)",
                                      s, padded));
  }
}

SignalShape VideoModalityBase::signal() const {
  return {format_.num_frames, format_.fps, channels_, format_.height, format_.width};
}

TokenLayout VideoModalityBase::layout() const {
  return {tokenizer_.grid(format_), tokenizer_.codebook_size()};
}

at::Tensor VideoModalityBase::posemb(int64_t dim) const {
  const auto g = tokenizer_.grid(format_);
  return sincos_3d(g[0], g[1], g[2], dim);
}

void SequenceModalityBase::set_profile(Profile profile) {
  format_ = StreamFormat{};
  tokenizer_ = SequenceTokenizerConfig::for_profile(profile);
}

void SequenceModalityBase::visit_config(ConfigVisitor& v) {
  format_.visit(v);
  v.section("tokenizer", tokenizer_);
  if (v.reading() && format_.num_frames % tokenizer_.patch_size != 0)
    v.fail("frames", fmt::format("{} samples are not a multiple of tokenizer.patch_size {}",
                                 format_.num_frames, tokenizer_.patch_size));
}

SignalShape SequenceModalityBase::signal() const {
  return {format_.num_frames, format_.fps, channels_, 0, 0};
}

TokenLayout SequenceModalityBase::layout() const {
  return {tokenizer_.grid(format_), tokenizer_.codebook_size};
}

at::Tensor SequenceModalityBase::posemb(int64_t dim) const {
  return sincos_1d(tokenizer_.grid(format_)[0], dim);
}

}  // namespace egom2p::models
