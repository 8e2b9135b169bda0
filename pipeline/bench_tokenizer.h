#pragma once
// `egom2p bench tokenizer` for a sequence modality: encode and decode clips/s of its tokenizer
// (random weights at the config's profile) on random clips.

#include "framework/modality/modality.h"

#include <cstdint>

namespace egom2p::pipeline {

struct TokenizerThroughput {
  int64_t parameters = 0, codebook = 0, batch = 0, repeats = 0;
  double encode_s = 0, decode_s = 0;  // over all repeats, after one warm-up of each
  double clips() const { return static_cast<double>(batch * repeats); }
};

/// `repeats` encodes, then decodes, of a batch of `batch` random clips of the modality.
TokenizerThroughput time_sequence_tokenizer(const Modality& modality, int64_t batch, int64_t repeats);

}  // namespace egom2p::pipeline
