#include "models/tokenizer_configs.h"

namespace egom2p::models {

VideoTokenizerConfig VideoTokenizerConfig::for_profile(Profile profile) {
  VideoTokenizerConfig c;
  // A 64000-way head is infeasible on CPU at tiny size (DESIGN 1.1): tiny uses 1000 codes.
  if (profile == Profile::kTiny) c.fsq_levels = {8, 5, 5, 5};
  return c;
}

void VideoTokenizerConfig::visit(ConfigVisitor& v) {
  v.key("temporal_compression", temporal_compression, "frames per latent frame (causal)")
      .at_least(1);
  v.key("spatial_compression", spatial_compression, "pixels per latent cell, per side")
      .at_least(1);
  v.key("fsq_levels", fsq_levels, "FSQ levels per latent channel; codebook = product")
      .non_empty()
      .at_least(2);
  if (v.reading() && codebook_size() > kMaxCodebookSize)
    v.fail("fsq_levels", fmt::format("codebook of {} codes exceeds the token database's {} "
                                     "(uint16 tokens)",
                                     codebook_size(), kMaxCodebookSize));
}

int64_t VideoTokenizerConfig::codebook_size() const {
  int64_t n = 1;
  for (int64_t l : fsq_levels) n *= l;
  return n;
}

std::vector<int64_t> VideoTokenizerConfig::grid(const VideoFormat& f) const {
  // H and W are padded to multiples of 16 (the two Haar levels and the encoder's strides).
  auto padded = [](int64_t x) { return (x + 15) / 16 * 16; };
  const int64_t t = 1 + (f.num_frames - 1 + temporal_compression - 1) / temporal_compression;
  return {t, padded(f.height) / spatial_compression, padded(f.width) / spatial_compression};
}

SequenceTokenizerConfig SequenceTokenizerConfig::for_profile(Profile profile) {
  SequenceTokenizerConfig c;
  if (profile == Profile::kTiny) {
    c.dim = 128;
    c.num_layers = 2;
    c.num_heads = 4;
  }
  return c;
}

void SequenceTokenizerConfig::visit(ConfigVisitor& v) {
  v.key("patch_size", patch_size, "samples per token (Conv1d kernel and stride)").at_least(1);
  v.key("codebook_size", codebook_size, "codes in the cosine-sim codebook")
      .in_range(2, kMaxCodebookSize);
  v.key("code_dim", code_dim, "dimension of the code space").at_least(1);
  v.key("dim", dim, "transformer width").at_least(1);
  v.key("num_layers", num_layers, "transformer blocks in the encoder and in the decoder")
      .at_least(1);
  v.key("num_heads", num_heads, "attention heads").at_least(1);
  if (v.reading() && dim % num_heads != 0)
    v.fail("num_heads", fmt::format("dim {} is not divisible by num_heads {}", dim, num_heads));
}

std::vector<int64_t> SequenceTokenizerConfig::grid(const StreamFormat& f) const {
  return {(f.num_frames - patch_size) / patch_size + 1};
}

}  // namespace egom2p::models
