#pragma once
// NVIDIA's released Cosmos DV tokenizers (encoder.jit and decoder.jit of e.g.
// Cosmos-0.1-Tokenizer-DV4x8x8: the traced encoder_jit() = {encoder, quant_conv, quantizer} and
// decoder_jit() = {inv_quant, post_quant_conv, decoder} of cosmos_tokenizer/networks/
// discrete_video.py) as this project's `network: cosmos` tokenizer. Widths, levels, blocks, the
// attention layout, the patch and the FSQ levels come from the archives' tensors; the compression
// factors, which no tensor shows, from the caller (the release's name: DV4x8x8 is temporal 4,
// spatial 8).

#include <string>

#include "framework/io/torchscript_archive.h"
#include "models/cosmos_tokenizer.h"
#include "models/tokenizer_configs.h"

namespace egom2p::models {

struct OfficialCosmos {
  VideoTokenizerConfig config;  // network: cosmos
  int64_t in_channels = 3;
  int64_t encoder_parameters = 0, decoder_parameters = 0;
};

/// DataError naming the file and the tensor for archives that are not a Cosmos DV encoder /
/// decoder, or not one pair (different widths, levels, codes).
OfficialCosmos describe_official_cosmos(const ScriptArchive& encoder, const ScriptArchive& decoder,
                                        int64_t spatial_compression, int64_t temporal_compression);

/// Copies the archives' tensors into `tokenizer` under their own names; a DataError lists the
/// missing, unexpected and wrongly shaped tensors by name.
void load_official_cosmos_state(CosmosTokenizer& tokenizer, const ScriptArchive& encoder, const ScriptArchive& decoder);

}  // namespace egom2p::models
