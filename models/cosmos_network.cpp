#include "models/cosmos_network.h"

#include "framework/runtime/error.h"

#include <torch/torch.h>

#include <algorithm>

namespace egom2p::models {
namespace F = torch::nn::functional;
namespace {

int64_t log2_exact(int64_t n, const char* what) {
  int64_t k = 0;
  while ((int64_t{1} << k) < n) ++k;
  EGOM2P_CHECK(n >= 1 && (int64_t{1} << k) == n, UsageError, "cosmos: {} {} is not a power of 2", what, n);
  return k;
}

bool contains(const std::vector<int64_t>& v, int64_t x) { return std::find(v.begin(), v.end(), x) != v.end(); }

}  // namespace

int64_t CosmosLayout::patch_levels() const { return log2_exact(patch_size, "patch_size"); }

int64_t CosmosLayout::spatial_steps() const {
  return log2_exact(spatial_compression, "spatial_compression") - patch_levels();
}

int64_t CosmosLayout::temporal_steps() const {
  return log2_exact(temporal_compression, "temporal_compression") - patch_levels();
}

bool CosmosLayout::encoder_attends(int64_t level) const {
  return contains(attn_resolutions, (resolution / patch_size) >> level);
}

bool CosmosLayout::decoder_attends(int64_t level) const {
  // The decoder's nominal side starts at the smallest and doubles at every level but the last.
  return contains(attn_resolutions, ((resolution / patch_size) >> (levels() - 1)) << (levels() - 1 - level));
}

std::pair<bool, bool> CosmosLayout::downsamples(int64_t level) const {
  return {level < spatial_steps(), level < temporal_steps()};
}

std::pair<bool, bool> CosmosLayout::upsamples(int64_t level) const {
  const int64_t reverse = levels() - 1 - level;
  const bool temporal = legacy_mode ? reverse < temporal_steps() : 0 < reverse && reverse < temporal_steps() + 1;
  const bool spatial = temporal || (reverse < spatial_steps() && spatial_steps() > temporal_steps());
  return {spatial, temporal};
}

void CosmosLayout::validate() const {
  EGOM2P_CHECK(levels() >= 1 && channels > 0 && num_res_blocks >= 1 && z_channels > 0 && in_channels > 0, UsageError,
               "cosmos: channels, channels_mult, num_res_blocks, z_channels must be positive");
  for (const int64_t m : channels_mult)
    EGOM2P_CHECK(m > 0, UsageError, "cosmos: channel multiplier {} is not positive", m);
  EGOM2P_CHECK(
      spatial_steps() >= 0 && spatial_steps() <= levels() && temporal_steps() >= 0 && temporal_steps() <= levels(),
      UsageError, "cosmos: compression {}x{} with patch {} and {} levels is not a Cosmos layout", temporal_compression,
      spatial_compression, patch_size, levels());
}

CosmosLevelImpl::CosmosLevelImpl(int64_t in, int64_t out, int64_t blocks, bool attends) {
  block_ = register_module("block", torch::nn::ModuleList());
  attn_ = register_module("attn", torch::nn::ModuleList());
  for (int64_t b = 0; b < blocks; ++b, in = out) {
    block_->push_back(CosmosResBlock(in, out));
    if (attends) attn_->push_back(cosmos_attention_pair(out));
  }
}

void CosmosLevelImpl::add_downsample(int64_t channels, std::pair<bool, bool> st) {
  downsample_ = register_module("downsample", CosmosDownsample(channels, st.first, st.second));
}

void CosmosLevelImpl::add_upsample(int64_t channels, std::pair<bool, bool> st) {
  upsample_ = register_module("upsample", CosmosUpsample(channels, st.first, st.second));
}

at::Tensor CosmosLevelImpl::forward(at::Tensor x) {
  for (size_t i = 0; i < block_->size(); ++i) {
    x = block_[i]->as<CosmosResBlock>()->forward(x);
    if (!attn_->is_empty()) x = attn_[i]->as<torch::nn::Sequential>()->forward(x);
  }
  if (downsample_) x = downsample_(x);
  if (upsample_) x = upsample_(x);
  return x;
}

CosmosMidImpl::CosmosMidImpl(int64_t channels) {
  block_1_ = register_module("block_1", CosmosResBlock(channels, channels));
  attn_1_ = register_module("attn_1", cosmos_attention_pair(channels));
  block_2_ = register_module("block_2", CosmosResBlock(channels, channels));
}

at::Tensor CosmosMidImpl::forward(const at::Tensor& x) { return block_2_(attn_1_->forward(block_1_(x))); }

CosmosEncoderImpl::CosmosEncoderImpl(const CosmosLayout& l) {
  l.validate();
  conv_in_ = register_module("conv_in", cosmos_factorized_conv(l.band_channels(), l.channels));
  down_ = register_module("down", torch::nn::ModuleList());
  int64_t width = l.channels;
  for (int64_t i = 0; i < l.levels(); ++i) {
    const int64_t out = l.channels * l.channels_mult[static_cast<size_t>(i)];
    CosmosLevel level(width, out, l.num_res_blocks, l.encoder_attends(i));
    if (i != l.levels() - 1) level->add_downsample(out, l.downsamples(i));
    down_->push_back(level);
    width = out;
  }
  mid_ = register_module("mid", CosmosMid(width));
  norm_out_ = register_module("norm_out", CosmosNorm(width));
  conv_out_ = register_module("conv_out", cosmos_factorized_conv(width, l.z_channels));
}

at::Tensor CosmosEncoderImpl::forward(const at::Tensor& bands) {
  at::Tensor h = conv_in_->forward(bands);
  for (const auto& level : *down_) h = level->as<CosmosLevel>()->forward(h);
  h = mid_(h);
  return conv_out_->forward(F::silu(norm_out_(h)));
}

CosmosDecoderImpl::CosmosDecoderImpl(const CosmosLayout& l) {
  l.validate();
  int64_t width = l.channels * l.channels_mult.back();
  conv_in_ = register_module("conv_in", cosmos_factorized_conv(l.z_channels, width));
  mid_ = register_module("mid", CosmosMid(width));
  std::vector<CosmosLevel> levels(static_cast<size_t>(l.levels()), nullptr);
  for (int64_t i = l.levels() - 1; i >= 0; --i) {
    const int64_t out = l.channels * l.channels_mult[static_cast<size_t>(i)];
    CosmosLevel level(width, out, l.num_res_blocks + 1, l.decoder_attends(i));
    if (i != 0) level->add_upsample(out, l.upsamples(i));
    levels[static_cast<size_t>(i)] = level;
    width = out;
  }
  up_ = register_module("up", torch::nn::ModuleList());
  for (const CosmosLevel& level : levels) up_->push_back(level);
  norm_out_ = register_module("norm_out", CosmosNorm(width));
  conv_out_ = register_module("conv_out", cosmos_factorized_conv(width, l.band_channels()));
}

at::Tensor CosmosDecoderImpl::forward(const at::Tensor& z) {
  at::Tensor h = mid_(conv_in_->forward(z));
  for (int64_t i = static_cast<int64_t>(up_->size()) - 1; i >= 0; --i)
    h = up_[static_cast<size_t>(i)]->as<CosmosLevel>()->forward(h);
  return conv_out_->forward(F::silu(norm_out_(h)));
}

}  // namespace egom2p::models
