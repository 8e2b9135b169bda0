#include "models/torchscript_tokenizer.h"

#include "framework/runtime/error.h"
#include "models/video_tokenizer.h"

#include <fmt/ranges.h>
#include "models/torchscript_util.h"

#include <torch/script.h>

#include <filesystem>

namespace egom2p::models {

struct TorchScriptTokenizer::Modules {
  torch::jit::Module encoder, decoder;
  int64_t net_channels = 3;
};

namespace {

torch::jit::Module load_script(const std::string& path, const char* role) { return load_torchscript(path, role); }

// The encoder's indices: a tensor, or the first element of a tuple (Cosmos returns (indices, codes)).
at::Tensor indices_of(const c10::IValue& out, const std::string& path) {
  if (out.isTensor()) return out.toTensor();
  if (out.isTuple() && !out.toTupleRef().elements().empty() && out.toTupleRef().elements()[0].isTensor())
    return out.toTupleRef().elements()[0].toTensor();
  throw DataError(fmt::format("{}: the encoder returned neither a tensor nor a tuple of tensors", path));
}

at::Tensor run(torch::jit::Module& m, const at::Tensor& input, const std::string& path, const char* role) {
  try {
    torch::NoGradGuard no_grad;
    return role[0] == 'e' ? indices_of(m.forward({input}), path) : m.forward({input}).toTensor();
  } catch (const c10::Error& e) {
    throw DataError(fmt::format("{}: the TorchScript {} failed on a [{}] input: {}", path, role,
                                fmt::join(input.sizes(), ", "), e.what_without_backtrace()));
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {  // the interpreter's own errors (torch::jit::JITException)
    throw DataError(fmt::format("{}: the TorchScript {} failed on a [{}] input: {}", path, role,
                                fmt::join(input.sizes(), ", "), e.what()));
  }
}

}  // namespace

TorchScriptTokenizer::TorchScriptTokenizer(const TorchScriptTokenizerOptions& o)
    : options_(o), modules_(std::make_unique<Modules>()) {
  modules_->encoder = load_script(o.encoder_path, "encoder");
  modules_->decoder = load_script(o.decoder_path, "decoder");
  modules_->net_channels = o.channels == 1 ? 3 : o.channels;
  // Probe: a grey clip must come back as the expected grid and, decoded, as >= T frames of H x W.
  const at::Tensor probe = at::zeros({1, o.frames, o.channels, o.height, o.width});
  const at::Tensor tokens = encode(probe, {});
  const at::Tensor video = decode(tokens);
  EGOM2P_CHECK(video.size(1) == o.frames, DataError, "{}: the decoder returned {} frames for a {}-frame clip",
               o.decoder_path, video.size(1), o.frames);
}

TorchScriptTokenizer::~TorchScriptTokenizer() = default;

at::Tensor TorchScriptTokenizer::encode(const at::Tensor& x, const at::Tensor& mask) {
  const TorchScriptTokenizerOptions& o = options_;
  EGOM2P_CHECK(x.dim() == 5 && x.size(1) == o.frames && x.size(2) == o.channels, DataError,
               "torchscript tokenizer: expected [B, {}, {}, H, W] input", o.frames, o.channels);
  at::Tensor in = mask.defined() ? at::where(video_mask(mask, x), x, at::zeros_like(x)) : x;
  in = in.permute({0, 2, 1, 3, 4}).expand({-1, modules_->net_channels, -1, -1, -1}).contiguous();
  const at::Tensor idx = run(modules_->encoder, in, o.encoder_path, "encoder");
  const std::vector<int64_t> want{x.size(0), o.grid[0], o.grid[1], o.grid[2]};
  EGOM2P_CHECK(idx.sizes() == at::IntArrayRef(want) && !at::isFloatingType(idx.scalar_type()), DataError,
               "{}: the encoder returned {} [{}], expected integer indices [{}]", o.encoder_path,
               c10::toString(idx.scalar_type()), fmt::join(idx.sizes(), ", "), fmt::join(want, ", "));
  const at::Tensor flat = idx.to(at::kLong).flatten(1);
  EGOM2P_CHECK(flat.numel() == 0 || (flat.min().item<int64_t>() >= 0 && flat.max().item<int64_t>() < o.codebook_size),
               DataError, "{}: the encoder returned indices outside [0, {})", o.encoder_path, o.codebook_size);
  return flat;
}

at::Tensor TorchScriptTokenizer::decode(const at::Tensor& tokens) {
  const TorchScriptTokenizerOptions& o = options_;
  const int64_t n = o.grid[0] * o.grid[1] * o.grid[2];
  EGOM2P_CHECK(tokens.dim() == 2 && tokens.size(1) == n, DataError, "torchscript tokenizer: expected [B, {}] tokens",
               n);
  const at::Tensor video =
      run(modules_->decoder, tokens.view({tokens.size(0), o.grid[0], o.grid[1], o.grid[2]}), o.decoder_path, "decoder");
  EGOM2P_CHECK(video.dim() == 5 && video.size(0) == tokens.size(0) && video.size(1) == modules_->net_channels &&
                   video.size(2) >= o.frames && video.size(3) == o.height && video.size(4) == o.width,
               DataError, "{}: the decoder returned [{}], expected [{}, {}, >= {}, {}, {}]", o.decoder_path,
               fmt::join(video.sizes(), ", "), tokens.size(0), modules_->net_channels, o.frames, o.height, o.width);
  at::Tensor v = video.to(at::kFloat).narrow(2, 0, o.frames);
  if (o.channels == 1) v = v.mean(1, /*keepdim=*/true);
  return v.permute({0, 2, 1, 3, 4}).contiguous();
}

TokenizerLoss TorchScriptTokenizer::loss(const at::Tensor&, const at::Tensor&) {
  throw UsageError(
      fmt::format("{}: a TorchScript tokenizer is pretrained and inference-only; train the "
                  "built-in tokenizer instead (leave torchscript_encoder empty)",
                  options_.encoder_path));
}

namespace {

class TorchScriptFeatures final : public FeatureNetwork {
 public:
  TorchScriptFeatures(torch::jit::Module module, std::string path)
      : module_(std::move(module)), path_(std::move(path)) {
    for (auto p : module_.parameters()) p.set_requires_grad(false);
  }
  at::Tensor features(const at::Tensor& images) override {
    try {
      const c10::IValue out = module_.forward({images});
      EGOM2P_CHECK(out.isTensor(), DataError, "{}: the feature network must return a tensor", path_);
      return out.toTensor();
    } catch (const c10::Error& e) {
      throw DataError(fmt::format("{}: the feature network failed: {}", path_, e.what_without_backtrace()));
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw DataError(fmt::format("{}: the feature network failed: {}", path_, e.what()));
    }
  }

 private:
  torch::jit::Module module_;
  std::string path_;
};

}  // namespace

std::shared_ptr<FeatureNetwork> load_feature_network(const std::string& path, int64_t height, int64_t width) {
  auto net = std::make_shared<TorchScriptFeatures>(load_script(path, "feature network"), path);
  torch::NoGradGuard no_grad;
  net->features(at::zeros({1, 3, height, width}));  // probe: its operators run on this input
  return net;
}

}  // namespace egom2p::models
