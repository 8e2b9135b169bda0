#pragma once
// The official camera and gaze tokenizers (checkpoint-cam.pth, checkpoint-gaze.pth) as this
// project's tokenizer folders (config.yaml + tokenizer.pt, what tokenizer train writes) and back,
// and the official token and signal files: `egom2p import vqvae`, `egom2p export --tokenizer`,
// `egom2p tokenizer encode | decode`.

#include <ATen/core/Tensor.h>

#include <string>
#include <vector>

#include "framework/modality/modality.h"

namespace egom2p::pipeline {

/// Writes the tokenizer folder `out` atomically; DataError naming the checkpoint when it is not an
/// official tokenizer of `modality`. Returns a one-line description.
std::string import_official_vqvae(const std::string& modality, const std::string& checkpoint, const std::string& out);

/// An official tokenizer checkpoint ({'model', 'args'}) of a tokenizer folder of layout official.
void export_official_vqvae(const std::string& tokenizer, const std::string& out);

/// Tokens as the official token files hold them: the modality's grid, int32 for video (as the
/// official rgb tokens), int64 for streams (as its camera and gaze tokens).
at::Tensor official_token_array(const Modality& modality, const at::Tensor& tokens);

/// A token file (.npz arr_0 or .npy) as [num_tokens] int64 ids of `modality`: DataError naming the
/// file for another count, a float array or an id outside [0, vocab).
at::Tensor read_token_file(const std::string& path, const Modality& modality);

/// tokenizer encode: a signal file (the modality's footage: a video, .npy poses, .npy gaze) ->
/// FILE.npz.
std::string encode_file(const std::string& tokenizer, const std::string& input, const std::string& out,
                        const FootageOptions& options);
/// tokenizer decode: a token file -> the decoded signal as .npy float32 [frames, ...].
std::string decode_file(const std::string& tokenizer, const std::string& input, const std::string& out);

}  // namespace egom2p::pipeline
