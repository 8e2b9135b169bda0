#pragma once
// NVIDIA's released Cosmos DV tokenizer (encoder.jit + decoder.jit) as this project's tokenizer
// folder for rgb or depth (`egom2p import cosmos`), and the official video token files both ways
// for `tokenizer encode | decode`.

#include <ATen/core/Tensor.h>

#include <string>

namespace egom2p::pipeline {

struct CosmosImportOptions {
  std::string modality = "rgb";  // rgb | depth (depth: its grey video on three channels)
  std::string encoder, decoder, out;
  int64_t spatial_compression = 8, temporal_compression = 4;  // DV4x8x8
};

/// Writes the tokenizer folder `out` atomically; DataError naming the archive for files that are
/// not a Cosmos DV pair. Returns a one-line description.
std::string import_official_cosmos(const CosmosImportOptions& options);

/// Frames, height and width of a video file, an image folder, or an array of frames or depth
/// (.npy, .npz arr_0).
struct FootageSize {
  int64_t frames = 0, height = 0, width = 0;
};
FootageSize footage_size(const std::string& path);

}  // namespace egom2p::pipeline
