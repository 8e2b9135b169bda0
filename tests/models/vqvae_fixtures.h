#pragma once
// Inputs shared by the VQ-VAE tests: smooth camera-like streams and a tiny model config.

#include "models/sequence_vqvae.h"

#include <torch/torch.h>

namespace egom2p::models::test {

// Smooth camera-like streams: 9-D [6D rotation, translation] of a yawing, walking camera,
// relative to its first sample.
inline torch::Tensor trajectories(int64_t n, uint64_t seed) {
  torch::manual_seed(seed);
  const auto t = torch::arange(60, torch::kFloat).div(30).view({1, 60});
  const auto yaw_rate = torch::randn({n, 1}) * 0.8, speed = torch::rand({n, 1}) * 1.5,
             side = torch::randn({n, 1}) * 0.2;
  const auto yaw = yaw_rate * t;
  auto out = torch::zeros({n, 60, 9});
  out.select(2, 0) = torch::cos(yaw);            // r00
  out.select(2, 2) = -torch::sin(yaw);           // r20
  out.select(2, 4) = torch::ones_like(yaw);      // r11
  out.select(2, 6) = side * t;                   // tx
  out.select(2, 7) = 0.02 * torch::sin(12 * t);  // bob
  out.select(2, 8) = speed * t;                  // tz
  return out;
}

inline SequenceVqVaeOptions tiny() {
  SequenceVqVaeOptions o;
  o.channels = 9;
  o.config.dim = 64;
  o.config.num_layers = 2;
  o.config.num_heads = 4;
  o.config.codebook_size = 64;
  o.config.code_dim = 16;
  o.decay = 0.9;
  return o;
}

}  // namespace egom2p::models::test
