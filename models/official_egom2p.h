#pragma once
// The official EgoM2P checkpoint layout (lgen-sudo/EgoM2P: egom2p/models/egom2p_model.py, the
// checkpoint-main.pth of the release) in and out of this project's EgoM2P model. The official
// model is 4M's: per-modality encoder embeddings `encoder_embeddings.tok_<m>` (token table,
// modality embedding, fixed positions), decoder embeddings that keep a token table of their own
// tied to their output layer (`to_logits`), register tokens, blocks whose SwiGLU is fc2(silu(fc1
// x) * fc3 x), `decoder_proj_context` with a bias, and LayerNorms whose missing bias is a zero
// buffer. Here that is EgoM2PConfig with tie_heads false, context_bias true, norm_bias for the
// GELU models, register_tokens; tensors map one to one (modality name m <-> tok_m).

#include <map>
#include <string>
#include <vector>

#include "framework/io/pickle.h"
#include "models/egom2p_model.h"

namespace egom2p::models {

using StateDict = std::map<std::string, at::Tensor>;

/// What a checkpoint's keys lacked against a model: none of it empty is a DataError
/// "<source>: the checkpoint does not match <what>; missing keys: ...; unexpected keys: ...;
/// wrong shapes: ...".
struct StateMismatch {
  std::vector<std::string> missing, unexpected, wrong_shapes;
  void check(const std::string& source, const std::string& what) const;
};

/// The tensor `key` of a state dict; DataError naming `source` and the key when it is absent.
const at::Tensor& state_tensor(const StateDict& state, const std::string& key, const std::string& source);

/// A state dict (an OrderedDict of tensors) out of a checkpoint's pickle; DataError naming
/// `source`.
StateDict state_dict_of(const PickleValue& dict, const std::string& source);

/// What an official checkpoint says of its model: the architecture from the model name in its
/// args (egom2p_<size>_<e>e_<d>d_<gelu|swiglu>[_nobias]; an unofficial size gets 64 channels per
/// head, as every official size has) and the tensors' shapes (width, vocabularies, positions,
/// registers). DataError naming what is missing or not supported (qk-norm, causal decoders,
/// modalities only one side of the model has).
struct OfficialModel {
  std::string name;  // args.model
  EgoM2PConfig config;
  struct Modality {
    std::string name;  // this project's ("rgb"); official "tok_rgb"
    int64_t vocab_size = 0, num_tokens = 0;
  };
  std::vector<Modality> modalities;  // the official order (sorted names)
};
OfficialModel describe_official_model(const PickleValue& args, const StateDict& state, const std::string& source);

/// Copies the official tensors into `model` (built from describe_official_model's config). A
/// DataError lists every missing and unexpected key by name, and a tensor of another shape.
void load_official_state(EgoM2PImpl& model, const StateDict& state, const std::string& source);

/// The model's tensors under the official names and shapes (fp32), tied tensors shared, in the
/// official state_dict's order: what the official load_state_dict(strict=True) takes.
std::vector<std::pair<std::string, at::Tensor>> official_state(EgoM2PImpl& model);

/// The official model name for a config: egom2p_<size>_<e>e_<d>d_<gelu|swiglu_nobias>, the size
/// by width (384 tiny, 512 small, 768 base, 1024 large, 2048 xlarge); UsageError for another
/// width or a layout the official code cannot build (tied encoder heads, no context bias, ...).
std::string official_model_name(const EgoM2PConfig& config);

/// Whether an official model name (a kept args.model) describes `config`: its depths, MLP and
/// biases (its size word may be an unofficial one).
bool official_name_matches(const std::string& name, const EgoM2PConfig& config);

}  // namespace egom2p::models
