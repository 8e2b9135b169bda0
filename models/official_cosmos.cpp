#include "models/official_cosmos.h"

#include "framework/runtime/error.h"
#include "models/official_egom2p.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <torch/torch.h>

#include <cmath>
#include <set>

namespace egom2p::models {
namespace {

// Tensors of the traced modules that the project computes instead of loading: the Haar filters,
// the FSQ tables (checked against the weights below).
bool is_derived(const std::string& name) {
  for (const char* prefix : {"encoder.patcher3d.", "decoder.unpatcher3d.", "quantizer.", "inv_quant.quantizer."})
    if (name.rfind(prefix, 0) == 0) return true;
  return false;
}

const at::Tensor& tensor(const ScriptArchive& a, const std::string& name, const char* what) {
  const at::Tensor* t = a.find(name);
  if (!t) {
    std::vector<std::string> some;
    for (size_t i = 0; i < a.tensors.size() && i < 4; ++i) some.push_back(a.tensors[i].first);
    throw DataError(fmt::format("{}: not a Cosmos DV {} (no tensor {}; it holds {} tensors: {}{})", a.path, what, name,
                                a.tensors.size(), fmt::join(some, ", "), a.tensors.size() > 4 ? ", ..." : ""));
  }
  return *t;
}

int64_t count_indexed(const ScriptArchive& a, const std::string& before, const std::string& after) {
  int64_t n = 0;
  while (a.find(fmt::format("{}{}{}", before, n, after))) ++n;
  return n;
}

std::vector<bool> attention_levels(const ScriptArchive& a, const std::string& side, int64_t levels) {
  std::vector<bool> out;
  for (int64_t i = 0; i < levels; ++i) out.push_back(a.find(fmt::format("{}.{}.attn.0.0.q.conv3d.weight", side, i)));
  return out;
}

// The nominal resolution that gives the archives' attention layout with Cosmos' attention side 32
// (1024, the DV configs', when it fits).
int64_t attention_resolution(CosmosLayout l, const std::vector<bool>& enc, const std::vector<bool>& dec,
                             const std::string& source) {
  std::vector<int64_t> candidates{1024};
  for (int64_t r = l.patch_size; r <= (int64_t{1} << 20); r *= 2) candidates.push_back(r);
  for (const int64_t r : candidates) {
    l.resolution = r;
    bool fits = true;
    for (int64_t i = 0; i < l.levels(); ++i)
      fits = fits && l.encoder_attends(i) == enc[static_cast<size_t>(i)] &&
             l.decoder_attends(i) == dec[static_cast<size_t>(i)];
    if (fits) return r;
  }
  throw DataError(fmt::format("{}: attention at levels {} (encoder) / {} (decoder) is no Cosmos layout", source,
                              fmt::join(enc, ","), fmt::join(dec, ",")));
}

int64_t parameters_of(const ScriptArchive& a) {
  int64_t n = 0;
  for (const auto& [name, t] : a.tensors)
    if (!is_derived(name)) n += t.numel();
  return n;
}

// The encoder's layout and FSQ levels, from its tensors' names and shapes.
CosmosLayout encoder_layout(const ScriptArchive& enc, std::vector<int64_t>& fsq_levels) {
  CosmosLayout l;
  const at::Tensor& conv_in = tensor(enc, "encoder.conv_in.0.conv3d.weight", "encoder");
  if (const at::Tensor* p = enc.find("encoder.patcher3d.patch_size_buffer"))
    l.patch_size = p->flatten()[0].item<int64_t>();
  if (const at::Tensor* w = enc.find("encoder.patcher3d.wavelets"))
    EGOM2P_CHECK(w->numel() == 2 && std::abs(w->flatten()[0].item<double>() - 0.70710678) < 1e-6, DataError,
                 "{}: a patcher with the filter {} (only the Haar patcher of the DV tokenizers, 0.7071, is supported)",
                 enc.path, w->flatten()[0].item<double>());
  const int64_t bands = l.patch_size * l.patch_size * l.patch_size;
  EGOM2P_CHECK(conv_in.dim() == 5 && conv_in.size(1) % bands == 0, DataError,
               "{}: encoder.conv_in.0 takes {} channels, not a multiple of the {} Haar bands", enc.path,
               conv_in.size(1), bands);
  l.in_channels = conv_in.size(1) / bands;
  l.channels = conv_in.size(0);
  const int64_t levels = count_indexed(enc, "encoder.down.", ".block.0.conv1.0.conv3d.weight");
  EGOM2P_CHECK(levels > 0, DataError, "{}: not a Cosmos DV encoder (no encoder.down.0)", enc.path);
  l.num_res_blocks = count_indexed(enc, "encoder.down.0.block.", ".conv1.0.conv3d.weight");
  l.channels_mult.clear();
  for (int64_t i = 0; i < levels; ++i) {
    const int64_t width =
        tensor(enc, fmt::format("encoder.down.{}.block.0.conv1.0.conv3d.weight", i), "encoder").size(0);
    EGOM2P_CHECK(width % l.channels == 0, DataError, "{}: level {} is {} wide, not a multiple of {}", enc.path, i,
                 width, l.channels);
    l.channels_mult.push_back(width / l.channels);
  }
  l.z_channels = tensor(enc, "encoder.conv_out.1.conv3d.weight", "encoder").size(0);
  const at::Tensor& quant = tensor(enc, "quant_conv.conv3d.weight", "encoder");
  const at::Tensor& fsq = tensor(enc, "quantizer._levels", "encoder (FSQ)");
  fsq_levels.clear();
  for (int64_t i = 0; i < fsq.numel(); ++i) fsq_levels.push_back(fsq.flatten()[i].item<int64_t>());
  EGOM2P_CHECK(quant.size(0) == fsq.numel(), DataError, "{}: quant_conv gives {} channels for {} FSQ levels", enc.path,
               quant.size(0), fsq.numel());
  return l;
}

// DataError unless the decoder is the partner of an encoder of layout l and those FSQ levels.
void check_decoder(const ScriptArchive& dec, const ScriptArchive& enc, const CosmosLayout& l,
                   const std::vector<int64_t>& fsq_levels) {
  const auto expect = [&](const std::string& name, int64_t dim, int64_t value) {
    const at::Tensor& t = tensor(dec, name, "decoder");
    EGOM2P_CHECK(t.size(dim) == value, DataError,
                 "{}: {} has {} where the encoder {} needs {}: the encoder and decoder are not one tokenizer", dec.path,
                 name, t.size(dim), enc.path, value);
  };
  const auto q = static_cast<int64_t>(fsq_levels.size());
  expect("post_quant_conv.conv3d.weight", 1, q);
  if (const at::Tensor* dec_levels = dec.find("inv_quant.quantizer._levels"))
    EGOM2P_CHECK(dec_levels->to(at::kLong).equal(at::tensor(fsq_levels, at::kLong)), DataError,
                 "{}: FSQ levels differ from {}'s: the encoder and decoder are not one tokenizer", dec.path, enc.path);
  expect("decoder.conv_in.0.conv3d.weight", 1, l.z_channels);
  expect("decoder.conv_out.1.conv3d.weight", 0, l.band_channels());
  EGOM2P_CHECK(count_indexed(dec, "decoder.up.", ".block.0.conv1.0.conv3d.weight") == l.levels(), DataError,
               "{}: decoder levels differ from {}'s {}: the encoder and decoder are not one tokenizer", dec.path,
               enc.path, l.levels());
  for (int64_t i = 0; i < l.levels(); ++i)
    expect(fmt::format("decoder.up.{}.block.0.conv1.0.conv3d.weight", i), 0,
           l.channels * l.channels_mult[static_cast<size_t>(i)]);
  const int64_t blocks = count_indexed(dec, "decoder.up.0.block.", ".conv1.0.conv3d.weight");
  EGOM2P_CHECK(blocks == l.num_res_blocks + 1, DataError,
               "{}: decoder levels have {} blocks; a Cosmos decoder has the encoder's {} + 1", dec.path, blocks,
               l.num_res_blocks);
}

VideoTokenizerConfig config_of(const CosmosLayout& l, std::vector<int64_t> fsq_levels) {
  VideoTokenizerConfig c;
  c.network = "cosmos";
  c.fsq_levels = std::move(fsq_levels);
  c.channels = l.channels;
  c.channel_mult = l.channels_mult;
  c.encoder_blocks = l.num_res_blocks;
  c.decoder_blocks = l.num_res_blocks + 1;
  c.z_channels = l.z_channels;
  c.attention_resolutions = l.attn_resolutions;
  c.resolution = l.resolution;
  c.patch_size = l.patch_size;
  c.spatial_compression = l.spatial_compression;
  c.temporal_compression = l.temporal_compression;
  return c;
}

}  // namespace

OfficialCosmos describe_official_cosmos(const ScriptArchive& enc, const ScriptArchive& dec, int64_t spatial,
                                        int64_t temporal) {
  std::vector<int64_t> fsq_levels;
  CosmosLayout l = encoder_layout(enc, fsq_levels);
  l.spatial_compression = spatial;
  l.temporal_compression = temporal;
  check_decoder(dec, enc, l, fsq_levels);
  l.resolution = attention_resolution(l, attention_levels(enc, "encoder.down", l.levels()),
                                      attention_levels(dec, "decoder.up", l.levels()), enc.path);
  try {
    l.validate();
  } catch (const UsageError& e) {
    throw DataError(fmt::format("{}: {}", enc.path, e.what()));
  }
  OfficialCosmos out;
  out.config = config_of(l, std::move(fsq_levels));
  out.in_channels = l.in_channels;
  out.encoder_parameters = parameters_of(enc);
  out.decoder_parameters = parameters_of(dec);
  return out;
}

void load_official_cosmos_state(CosmosTokenizer& tokenizer, const ScriptArchive& enc, const ScriptArchive& dec) {
  StateMismatch m;
  std::set<std::string> used;
  torch::NoGradGuard no_grad;
  for (auto& item : tokenizer.named_parameters()) {
    const std::string& name = item.key();
    at::Tensor& target = item.value();
    const bool from_encoder = name.rfind("encoder.", 0) == 0 || name.rfind("quant_conv.", 0) == 0;
    const at::Tensor* source = (from_encoder ? enc : dec).find(name);
    if (!source) {
      m.missing.push_back(name);
    } else if (source->sizes() != target.sizes()) {
      m.wrong_shapes.push_back(fmt::format("{} [{}] (expected [{}])", name, fmt::join(source->sizes(), ", "),
                                           fmt::join(target.sizes(), ", ")));
    } else {
      target.copy_(*source);
      used.insert(name);
    }
  }
  for (const ScriptArchive* a : {&enc, &dec})
    for (const auto& [name, t] : a->tensors)
      if (!is_derived(name) && !used.count(name)) m.unexpected.push_back(name);
  m.check(enc.path + " + " + dec.path, "the Cosmos DV network");
}

}  // namespace egom2p::models
