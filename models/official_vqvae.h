#pragma once
// The official EgoM2P camera and gaze tokenizers (checkpoint-cam.pth, checkpoint-gaze.pth: the
// Transformer VQ-VAE of egom2p/vq/vqvae.py with CamTransformer / GazeTransformer networks and the
// cosine "lucid" quantizer) in and out of this project's SequenceVqVae (layout official). Width and
// depth are not in the checkpoint's args: they come from the tensors' shapes.

#include <string>
#include <vector>

#include "framework/io/pickle.h"
#include "models/official_egom2p.h"
#include "models/sequence_vqvae.h"

namespace egom2p::models {

struct OfficialVqVae {
  std::string domain;  // args.domain: cam | gaze
  int64_t channels = 0, frames = 0;
  SequenceTokenizerConfig config;  // layout official
  /// The standardization the official code applies before the encoder and undoes after the
  /// decoder: CAM_MEAN / CAM_STD of egom2p/utils/data_constants.py for the camera's 9-D poses,
  /// 0.5 / 0.5 for gaze in [0, 1].
  std::vector<double> mean, std;
};

/// DataError naming `source` for a checkpoint of another quantizer or network, or without args.
OfficialVqVae describe_official_vqvae(const PickleValue& args, const StateDict& state, const std::string& source);

/// Copies the official tensors (and the standardization) into `model`; a DataError lists missing
/// and unexpected keys by name.
void load_official_vqvae_state(SequenceVqVae& model, const OfficialVqVae& info, const StateDict& state,
                               const std::string& source);

/// The model's tensors under the official names and shapes: what VQVAE.load_state_dict(strict=True)
/// takes.
std::vector<std::pair<std::string, at::Tensor>> official_vqvae_state(SequenceVqVae& model);

}  // namespace egom2p::models
