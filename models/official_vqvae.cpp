#include "models/official_vqvae.h"

#include <torch/torch.h>

#include <regex>
#include <set>

#include "framework/runtime/error.h"
#include "framework/util/text_util.h"

namespace egom2p::models {
namespace {

using K = PickleValue::Kind;

// egom2p/utils/data_constants.py: the camera tokenizer's standardization of its 9-D input.
const std::vector<double> kCamMean = {0.9330503976511908,    0.004411310479848365,  -0.004745505205447648,
                                      -0.004031105018382311, 0.9670221745404669,    0.01229744056849661,
                                      0.0025366981809852238, -0.002534521133857395, 0.03687088469884694};
const std::vector<double> kCamStd = {0.22410282941424692, 0.15409594854789294, 0.23538762722445528,
                                     0.151592393482513,   0.09890854498671052, 0.17871060521456542,
                                     0.16229749698697332, 0.11305994570310635, 0.22450155613920986};

const PickleValue& arg(const PickleValue& args, const char* name, const std::string& source) {
  const PickleValue* v = args.attribute(name);
  EGOM2P_CHECK(v, DataError, "{}: the checkpoint's args ({}) have no '{}' (not an official tokenizer checkpoint)",
               source, args.describe(), name);
  return *v;
}

/// Project name -> official name: the official blocks sit under encoder.blocks.i / decoder.blocks.i
/// with their attention under attn. and MLP under mlp.
std::string vqvae_official_key(const std::string& name) {
  static const std::vector<std::pair<std::regex, std::string>> rules = {
      {std::regex(R"(^(encoder|decoder)\.(\d+)\.(qkv|proj)\.)"), "$1.blocks.$2.attn.$3."},
      {std::regex(R"(^(encoder|decoder)\.(\d+)\.(fc1|fc2)\.)"), "$1.blocks.$2.mlp.$3."},
      {std::regex(R"(^(encoder|decoder)\.(\d+)\.(norm1|norm2)\.)"), "$1.blocks.$2.$3."},
      {std::regex(R"(^patch\.)"), "encoder.conv."},
      {std::regex(R"(^enc_norm\.)"), "encoder.norm_mlp."},
      {std::regex(R"(^enc_mlp1\.)"), "encoder.post_mlp.fc1."},
      {std::regex(R"(^enc_mlp2\.)"), "encoder.post_mlp.fc2."},
      {std::regex(R"(^dec_norm\.)"), "decoder.norm_mlp."},
      {std::regex(R"(^dec_mlp1\.)"), "decoder.post_mlp.fc1."},
      {std::regex(R"(^dec_mlp2\.)"), "decoder.post_mlp.fc2."},
      {std::regex(R"(^to_code\.)"), "quant_proj."},
      {std::regex(R"(^from_code\.)"), "post_quant_proj."},
      {std::regex(R"(^to_signal\.)"), "decoder.out_proj."},
      {std::regex(R"(^quantizer\.)"), "quantize._codebook."},
  };
  for (const auto& [pattern, replacement] : rules)
    if (std::regex_search(name, pattern)) return std::regex_replace(name, pattern, replacement);
  return name;
}

/// The official shape of a project tensor: 1x1 convolutions for the code projections.
std::vector<int64_t> vqvae_official_shape(const std::string& name, const at::Tensor& t) {
  if (name == "to_code.weight" || name == "from_code.weight") return {t.size(0), t.size(1), 1};
  return t.sizes().vec();
}

int64_t count_blocks(const StateDict& state, const std::string& side) {
  std::set<int64_t> ids;
  const std::regex block("^" + side + R"(\.blocks\.(\d+)\.)");
  std::smatch m;
  for (const auto& [key, t] : state)
    if (std::regex_search(key, m, block)) ids.insert(std::stoll(m[1].str()));
  return static_cast<int64_t>(ids.size());
}

}  // namespace

OfficialVqVae describe_official_vqvae(const PickleValue& args, const StateDict& state, const std::string& source) {
  OfficialVqVae out;
  out.domain = arg(args, "domain", source).as_string();
  EGOM2P_CHECK(out.domain == "cam" || out.domain == "gaze", DataError,
               "{}: a tokenizer of domain '{}' (the official camera and gaze tokenizers are cam and gaze)", source,
               out.domain);
  const std::string quantizer = arg(args, "quantizer_type", source).as_string();
  EGOM2P_CHECK(quantizer == "lucid" && arg(args, "norm_codes", source).as_bool(), DataError,
               "{}: quantizer '{}'{} (only the cosine lucid quantizer of the official tokenizers "
               "is supported)",
               source, quantizer, arg(args, "norm_codes", source).as_bool() ? "" : " without norm_codes");
  EGOM2P_CHECK(arg(args, "num_codebooks", source).as_int() == 1, DataError, "{}: {} codebooks (one is supported)",
               source, arg(args, "num_codebooks", source).as_int());
  const at::Tensor& conv = state_tensor(state, "encoder.conv.weight", source);  // [dim, channels, patch]
  EGOM2P_CHECK(conv.dim() == 3, DataError, "{}: encoder.conv.weight is [{}], expected [dim, channels, patch]", source,
               fmt::join(conv.sizes(), ", "));
  SequenceTokenizerConfig& c = out.config;
  c.layout = "official";
  c.dim = conv.size(0);
  out.channels = conv.size(1);
  c.patch_size = conv.size(2);
  EGOM2P_CHECK(c.patch_size == arg(args, "temporal_downsampling", source).as_int(), DataError,
               "{}: encoder.conv's kernel {} differs from args.temporal_downsampling {}", source, c.patch_size,
               arg(args, "temporal_downsampling", source).as_int());
  out.frames = arg(args, "num_frames", source).as_int();
  c.codebook_size = arg(args, "codebook_size", source).as_int();
  c.code_dim = arg(args, "latent_dim", source).as_int();
  c.num_layers = count_blocks(state, "encoder");
  EGOM2P_CHECK(c.num_layers > 0 && c.num_layers == count_blocks(state, "decoder"), DataError,
               "{}: {} encoder and {} decoder blocks (expected the same, at least one)", source, c.num_layers,
               count_blocks(state, "decoder"));
  c.num_heads = std::max<int64_t>(1, c.dim / 64);  // the official 768-wide ones have 12 heads of 64
  c.normalize = true;
  const bool cam = out.domain == "cam";
  EGOM2P_CHECK(out.channels == (cam ? 9 : 2), DataError, "{}: a {} tokenizer of {} channels (expected {})", source,
               out.domain, out.channels, cam ? 9 : 2);
  out.mean = cam ? kCamMean : std::vector<double>{0.5, 0.5};
  out.std = cam ? kCamStd : std::vector<double>{0.5, 0.5};
  return out;
}

void load_official_vqvae_state(SequenceVqVae& model, const OfficialVqVae& info, const StateDict& state,
                               const std::string& source) {
  torch::NoGradGuard no_grad;
  std::set<std::string> unused;
  for (const auto& [key, t] : state) unused.insert(key);
  unused.erase("quantize._codebook.initted");  // the codebook's k-means flag: nothing to load
  std::vector<std::string> missing, wrong;
  auto take = [&](const std::string& project, at::Tensor t, const std::string& key) {
    const auto it = state.find(key);
    if (it == state.end()) return missing.push_back(key);
    unused.erase(key);
    const std::vector<int64_t> shape = vqvae_official_shape(project, t);
    if (it->second.sizes().vec() != shape)
      return wrong.push_back(
          fmt::format("{} is [{}], expected [{}]", key, fmt::join(it->second.sizes(), ", "), fmt::join(shape, ", ")));
    t.copy_(it->second.reshape(t.sizes()));
  };
  for (auto& p : model.named_parameters()) take(p.key(), p.value(), vqvae_official_key(p.key()));
  for (auto& b : model.named_buffers()) {
    if (b.key() == "norm_mean" || b.key() == "norm_std") continue;
    if (b.key() == "posemb") {
      take(b.key(), b.value().unsqueeze(0), "encoder.position_embeddings");
      const auto dec = state.find("decoder.position_embeddings");
      if (dec != state.end()) {
        unused.erase(dec->first);
        EGOM2P_CHECK(dec->second.sizes() == b.value().unsqueeze(0).sizes() &&
                         (dec->second[0] - b.value()).abs().max().item<double>() == 0,
                     DataError, "{}: the decoder's position embeddings differ from the encoder's (one table here)",
                     source);
      }
      continue;
    }
    take(b.key(), b.value(), vqvae_official_key(b.key()));
  }
  StateMismatch{missing, {unused.begin(), unused.end()}, wrong}.check(source, "the tokenizer network");
  model.set_normalization(torch::tensor(info.mean, torch::kDouble).to(torch::kFloat),
                          torch::tensor(info.std, torch::kDouble).to(torch::kFloat));
}

std::vector<std::pair<std::string, at::Tensor>> official_vqvae_state(SequenceVqVae& model) {
  std::vector<std::pair<std::string, at::Tensor>> out;
  auto put = [&](const std::string& key, const at::Tensor& t) {
    out.emplace_back(key, t.detach().to(torch::kFloat).cpu().contiguous());
  };
  for (auto& p : model.named_parameters())
    put(vqvae_official_key(p.key()), p.value().view(vqvae_official_shape(p.key(), p.value())));
  for (auto& b : model.named_buffers()) {
    if (b.key() == "norm_mean" || b.key() == "norm_std") continue;
    if (b.key() == "posemb") {
      put("encoder.position_embeddings", b.value().unsqueeze(0));
      put("decoder.position_embeddings", b.value().unsqueeze(0));
      continue;
    }
    put(vqvae_official_key(b.key()), b.value());
  }
  put("quantize._codebook.initted", torch::ones({1}));
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

}  // namespace egom2p::models
