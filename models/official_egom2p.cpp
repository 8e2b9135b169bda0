#include "models/official_egom2p.h"

#include <torch/torch.h>

#include <algorithm>
#include <regex>
#include <set>

#include "framework/runtime/error.h"
#include "framework/util/text_util.h"

namespace egom2p::models {
namespace {

const std::map<std::string, std::pair<int64_t, int64_t>>& official_sizes() {  // name -> width, heads
  static const std::map<std::string, std::pair<int64_t, int64_t>> sizes = {
      {"tiny", {384, 6}}, {"small", {512, 8}}, {"base", {768, 12}}, {"large", {1024, 16}}, {"xlarge", {2048, 32}}};
  return sizes;
}

std::string official_modality(const std::string& name) { return "tok_" + name; }

/// One tensor of the model and the official keys that hold it: the first is read, the others are
/// the same tensor in the official model (a tied table, a shared modality embedding).
struct Mapped {
  std::string project;
  std::vector<std::string> official;
  at::Tensor tensor;
};

/// "encoder.0.mlp.w1.weight" -> "encoder.0.mlp.fc1.weight": the official SwiGLU is
/// fc2(silu(fc1 x) * fc3 x), ours w3(silu(w1 x) * w2 x).
std::string block_key(std::string name) {
  static const std::vector<std::pair<std::string, std::string>> renames = {
      {".mlp.w1.", ".mlp.fc1."}, {".mlp.w2.", ".mlp.fc3."}, {".mlp.w3.", ".mlp.fc2."}};
  for (const auto& [from, to] : renames) {
    const size_t at = name.find(from);
    if (at != std::string::npos) return name.replace(at, from.size(), to);
  }
  return name;
}

std::vector<Mapped> official_mapping(EgoM2PImpl& model) {
  const auto& mods = model.modalities();
  std::vector<Mapped> out;
  auto add = [&](const std::string& name, const at::Tensor& t) {
    const std::string index_of = name.substr(name.find('.') + 1);
    Mapped m{name, {}, t};
    if (name.rfind("token_embeddings.", 0) == 0) {
      const std::string mod = official_modality(mods.at(std::stoul(index_of)).name);
      m.official = {"encoder_embeddings." + mod + ".token_emb.weight"};
    } else if (name.rfind("heads.", 0) == 0) {
      const std::string mod = official_modality(mods.at(std::stoul(index_of)).name);
      m.official = {"decoder_embeddings." + mod + ".to_logits.weight",
                    "decoder_embeddings." + mod + ".token_emb.weight"};
    } else if (name.rfind("modality_embedding_", 0) == 0 || name.rfind("posemb_", 0) == 0) {
      const bool pos = name[0] == 'p';
      const std::string mod = official_modality(name.substr(name.find('_', pos ? 0 : 9) + 1));
      const std::string leaf = pos ? ".pos_emb" : ".mod_emb";
      m.official = {"encoder_embeddings." + mod + leaf, "decoder_embeddings." + mod + leaf};
    } else if (name.rfind("context_proj.", 0) == 0) {
      m.official = {"decoder_proj_context." + name.substr(13)};
    } else if (name.rfind("code_", 0) == 0) {
      throw UsageError(
          fmt::format("the official layout has no code embeddings ({}): model.code_embeddings must be false", name));
    } else {
      m.official = {block_key(name)};
    }
    out.push_back(std::move(m));
  };
  for (const auto& p : model.named_parameters()) add(p.key(), p.value());
  for (const auto& b : model.named_buffers()) add(b.key(), b.value());
  return out;
}

/// Official shape of a project tensor: modality embeddings, the mask token, positions and
/// registers carry leading unit axes there ([1, 1, D], [1, n, D]).
std::vector<int64_t> official_shape(const std::string& project, const at::Tensor& t) {
  const bool leading = project.rfind("modality_embedding_", 0) == 0 || project.rfind("posemb_", 0) == 0 ||
                       project == "mask_token" || project == "register_tokens";
  if (!leading) return t.sizes().vec();
  if (t.dim() == 1) return {1, 1, t.size(0)};
  return {1, t.size(0), t.size(1)};
}

/// LayerNorm weights whose bias the official model keeps as a zero buffer when it has none.
bool is_norm_weight(const std::string& name) {
  static const std::regex norm(R"((^|\.)(norm1|norm2|query_norm|context_norm|encoder_norm|decoder_norm)\.weight$)");
  return std::regex_search(name, norm);
}

}  // namespace

const at::Tensor& state_tensor(const StateDict& state, const std::string& key, const std::string& source) {
  const auto it = state.find(key);
  EGOM2P_CHECK(it != state.end(), DataError, "{}: no tensor '{}' in the checkpoint's model", source, key);
  return it->second;
}

void StateMismatch::check(const std::string& source, const std::string& what) const {
  EGOM2P_CHECK(missing.empty() && unexpected.empty() && wrong_shapes.empty(), DataError,
               "{}: the checkpoint does not match {}{}{}{}", source, what,
               missing.empty() ? "" : "; missing keys: " + join(missing, ", "),
               unexpected.empty() ? "" : "; unexpected keys: " + join(unexpected, ", "),
               wrong_shapes.empty() ? "" : "; wrong shapes: " + join(wrong_shapes, "; "));
}

StateDict state_dict_of(const PickleValue& dict, const std::string& source) {
  EGOM2P_CHECK(dict.is(PickleValue::Kind::kDict), DataError, "{}: 'model' is a {}, expected a state dict", source,
               dict.describe());
  StateDict out;
  for (const auto& [k, v] : dict.entries()) {
    EGOM2P_CHECK(k.is(PickleValue::Kind::kString) && v.is(PickleValue::Kind::kTensor), DataError,
                 "{}: state dict entry {} -> {} is not a named tensor", source, k.describe(), v.describe());
    out[k.as_string()] = v.as_tensor();
  }
  return out;
}

const std::regex& official_name_pattern() {
  static const std::regex pattern(R"(egom2p_([a-z0-9]+)_(\d+)e_(\d+)d_(gelu|swiglu)(_qknorm)?(_nobias)?(_causal)?)");
  return pattern;
}

OfficialModel describe_official_model(const PickleValue& args, const StateDict& state, const std::string& source) {
  const PickleValue* name = args.attribute("model");
  EGOM2P_CHECK(name && name->is(PickleValue::Kind::kString), DataError,
               "{}: the checkpoint's args ({}) name no model (args.model, e.g. "
               "egom2p_base_12e_12d_swiglu_nobias)",
               source, args.describe());
  OfficialModel out;
  out.name = name->as_string();
  std::smatch m;
  EGOM2P_CHECK(std::regex_match(out.name, m, official_name_pattern()), DataError,
               "{}: model '{}' is not an official EgoM2P name "
               "(egom2p_<size>_<e>e_<d>d_<gelu|swiglu>[_nobias])",
               source, out.name);
  EGOM2P_CHECK(!m[5].matched && !m[7].matched, DataError,
               "{}: model '{}': qk-norm and causal-decoder variants are not supported", source, out.name);
  EgoM2PConfig& c = out.config;
  const at::Tensor& mask_token = state_tensor(state, "mask_token", source);
  EGOM2P_CHECK(mask_token.dim() == 3 && mask_token.size(-1) > 0, DataError,
               "{}: mask_token is [{}], expected [1, 1, D]", source, fmt::join(mask_token.sizes(), ", "));
  c.dim = mask_token.size(-1);
  const auto size = official_sizes().find(m[1].str());
  c.heads = size != official_sizes().end() ? size->second.second : c.dim / 64;
  EGOM2P_CHECK(c.heads > 0 && c.dim % c.heads == 0, DataError, "{}: width {} does not split into heads of 64", source,
               c.dim);
  c.encoder_layers = std::stoll(m[2].str());
  c.decoder_layers = std::stoll(m[3].str());
  c.mlp = m[4].str();
  c.bias = !m[6].matched;
  c.norm_bias = c.mlp == "gelu";  // the GELU models use nn.LayerNorm, the SwiGLU ones a bias-free one
  c.context_bias = true;
  c.tie_heads = false;
  c.mlp_ratio = 4.0;
  const auto registers = state.find("register_tokens");
  EGOM2P_CHECK(registers == state.end() || registers->second.dim() == 3, DataError,
               "{}: register_tokens is [{}], expected [1, R, D]", source, fmt::join(registers->second.sizes(), ", "));
  c.register_tokens = registers == state.end() ? 0 : registers->second.size(1);
  std::set<std::string> encoder, decoder;
  for (const auto& [key, t] : state) {
    using Side = std::pair<std::string, std::set<std::string>*>;
    for (const Side& side : {Side{"encoder_embeddings.", &encoder}, Side{"decoder_embeddings.", &decoder}}) {
      const std::string& prefix = side.first;
      if (key.rfind(prefix, 0) == 0) {
        const std::string rest = key.substr(prefix.size());
        side.second->insert(rest.substr(0, rest.find('.')));
      }
    }
  }
  EGOM2P_CHECK(encoder == decoder, DataError,
               "{}: encoder modalities [{}] and decoder modalities [{}] differ (each modality must "
               "be both an input "
               "and a target)",
               source, join({encoder.begin(), encoder.end()}, ", "), join({decoder.begin(), decoder.end()}, ", "));
  EGOM2P_CHECK(!encoder.empty(), DataError, "{}: the model has no modality embeddings", source);
  for (const std::string& mod : encoder) {
    EGOM2P_CHECK(mod.rfind("tok_", 0) == 0, DataError,
                 "{}: modality '{}' is not a tokenized one (tok_<name>); only token modalities are "
                 "supported",
                 source, mod);
    const at::Tensor& table = state_tensor(state, "encoder_embeddings." + mod + ".token_emb.weight", source);
    const at::Tensor& pos = state_tensor(state, "encoder_embeddings." + mod + ".pos_emb", source);
    EGOM2P_CHECK(table.dim() == 2 && pos.dim() == 3, DataError,
                 "{}: {}'s token table is [{}] and its positions [{}], expected [V, D] and [1, n, D]", source, mod,
                 fmt::join(table.sizes(), ", "), fmt::join(pos.sizes(), ", "));
    out.modalities.push_back({mod.substr(4), table.size(0), pos.size(1)});
  }
  return out;
}

void load_official_state(EgoM2PImpl& model, const StateDict& state, const std::string& source) {
  torch::NoGradGuard no_grad;
  std::set<std::string> unused;
  for (const auto& [key, t] : state) unused.insert(key);
  std::vector<std::string> missing, wrong;
  for (Mapped& m : official_mapping(model)) {
    const auto it = state.find(m.official.front());
    if (it == state.end()) {
      missing.push_back(m.official.front());
      continue;
    }
    for (const std::string& key : m.official) unused.erase(key);
    const std::vector<int64_t> shape = official_shape(m.project, m.tensor);
    if (it->second.sizes().vec() != shape) {
      wrong.push_back(fmt::format("{} is [{}], expected [{}]", it->first, fmt::join(it->second.sizes(), ", "),
                                  fmt::join(shape, ", ")));
      continue;
    }
    m.tensor.copy_(it->second.reshape(m.tensor.sizes()));
  }
  // The bias-free LayerNorms' zero buffers have no counterpart here: they must be zero.
  for (auto it = unused.begin(); it != unused.end();) {
    const std::string& key = *it;
    const bool norm_bias = key.size() > 5 && key.compare(key.size() - 5, 5, ".bias") == 0 &&
                           is_norm_weight(key.substr(0, key.size() - 5) + ".weight");
    if (norm_bias && !model.config().norm_bias) {
      EGOM2P_CHECK(state.at(key).abs().max().item<double>() == 0, DataError,
                   "{}: {} is not zero, but the model's LayerNorms have no bias", source, key);
      it = unused.erase(it);
    } else {
      ++it;
    }
  }
  StateMismatch{missing, {unused.begin(), unused.end()}, wrong}.check(source, "the model");
}

std::vector<std::pair<std::string, at::Tensor>> official_state(EgoM2PImpl& model) {
  std::vector<std::pair<std::string, at::Tensor>> out;
  for (Mapped& m : official_mapping(model)) {
    const at::Tensor t = m.tensor.detach().to(at::kFloat).cpu().contiguous().view(official_shape(m.project, m.tensor));
    for (const std::string& key : m.official) out.emplace_back(key, t);
    if (!model.config().norm_bias && is_norm_weight(m.project))
      out.emplace_back(m.official.front().substr(0, m.official.front().size() - 7) + ".bias", at::zeros_like(t));
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

std::string official_model_name(const EgoM2PConfig& c) {
  EGOM2P_CHECK(!c.tie_heads && (c.context_bias || c.bias) && !c.code_embeddings && c.mlp_ratio == 4.0, UsageError,
               "the official EgoM2P code builds untied heads, a context bias, mlp_ratio 4 and no code "
               "embeddings "
               "(model.tie_heads false, model.context_bias true): this model has another layout");
  EGOM2P_CHECK(c.mlp == "gelu" ? c.bias && c.norm_bias : !c.bias && !c.norm_bias, UsageError,
               "the official {} models have {}: model.bias / model.norm_bias differ", c.mlp,
               c.mlp == "gelu" ? "biases everywhere" : "no biases");
  for (const auto& [size, wh] : official_sizes())
    if (wh.first == c.dim) {
      EGOM2P_CHECK(wh.second == c.heads, UsageError, "the official {} model has {} heads, this one {}", size, wh.second,
                   c.heads);
      return fmt::format("egom2p_{}_{}e_{}d_{}", size, c.encoder_layers, c.decoder_layers,
                         c.mlp == "gelu" ? "gelu" : "swiglu_nobias");
    }
  throw UsageError(
      fmt::format("width {} is none of the official sizes (384 tiny, 512 small, 768 base, 1024 large, 2048 "
                  "xlarge): name the model with --model-name",
                  c.dim));
}

bool official_name_matches(const std::string& name, const EgoM2PConfig& c) {
  std::smatch m;
  if (!std::regex_match(name, m, official_name_pattern()) || m[5].matched || m[7].matched) return false;
  const auto size = official_sizes().find(m[1].str());
  if (size != official_sizes().end() && size->second.first != c.dim) return false;
  return std::stoll(m[2].str()) == c.encoder_layers && std::stoll(m[3].str()) == c.decoder_layers &&
         m[4].str() == c.mlp && m[6].matched == !c.bias;
}

}  // namespace egom2p::models
