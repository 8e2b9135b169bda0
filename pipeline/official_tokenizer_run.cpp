#include "pipeline/official_tokenizer_run.h"

#include <torch/torch.h>

#include <filesystem>

#include "data/video_io.h"
#include "framework/config/config.h"
#include "framework/io/atomic_write.h"
#include "framework/io/module_io.h"
#include "framework/io/npy_file.h"
#include "framework/io/torch_file.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "models/cosmos_tokenizer.h"
#include "models/modality_bases.h"
#include "models/official_vqvae.h"
#include "pipeline/official_cosmos_run.h"
#include "pipeline/tokenizer_setup.h"

namespace egom2p::pipeline {
namespace fs = std::filesystem;
namespace {

std::vector<std::string> tokenizer_overrides(const models::OfficialVqVae& info, const std::string& out,
                                             const std::string& checkpoint) {
  const auto& c = info.config;
  const std::string t = "modalities." + info.domain + ".tokenizer.";
  return {"profile=base",
          "out=" + out,
          "tokenizer.modality=" + info.domain,
          "tokenizer.clips=" + checkpoint,  // what it was made from: no clip store
          fmt::format("modalities.{}.frames={}", info.domain, info.frames),
          t + "layout=official",
          fmt::format("{}dim={}", t, c.dim),
          fmt::format("{}num_layers={}", t, c.num_layers),
          fmt::format("{}num_heads={}", t, c.num_heads),
          fmt::format("{}patch_size={}", t, c.patch_size),
          fmt::format("{}codebook_size={}", t, c.codebook_size),
          fmt::format("{}code_dim={}", t, c.code_dim),
          t + "normalize=true"};
}

models::SequenceVqVae& vqvae_of(const std::shared_ptr<Tokenizer>& tokenizer, const std::string& what) {
  auto* vq = dynamic_cast<models::SequenceVqVae*>(tokenizer.get());
  EGOM2P_CHECK(vq, UsageError, "{}: not a stream tokenizer (Transformer VQ-VAE)", what);
  return *vq;
}

}  // namespace

std::string import_official_vqvae(const std::string& modality, const std::string& checkpoint, const std::string& out) {
  EGOM2P_CHECK(fs::is_regular_file(checkpoint), IoError, "{}: no such checkpoint", checkpoint);
  const PickleValue root = read_torch_pickle(checkpoint);
  EGOM2P_CHECK(root.is(PickleValue::Kind::kDict) && root.get("model") && root.get("args"), DataError,
               "{}: expected a dict with 'model' and 'args' (an official tokenizer checkpoint)", checkpoint);
  const models::StateDict state = models::state_dict_of(*root.get("model"), checkpoint);
  const models::OfficialVqVae info = models::describe_official_vqvae(*root.get("args"), state, checkpoint);
  EGOM2P_CHECK(info.domain == modality, DataError, "{}: a {} tokenizer, not a {} one (--modality)", checkpoint,
               info.domain, modality);
  Config config = load_config("", tokenizer_overrides(info, out, checkpoint));
  const std::shared_ptr<Tokenizer> tokenizer = config.modality(modality).make_tokenizer();
  models::load_official_vqvae_state(vqvae_of(tokenizer, checkpoint), info, state, checkpoint);
  AtomicDir dir(out);
  save_module(*tokenizer, (dir.temp_path() / kTokenizerWeightsFile).string());
  write_file_atomic(dir.temp_path() / kTokenizerConfigFile, config.dump());
  dir.commit();
  return fmt::format("{} tokenizer: {} codes of {}, width {}, {} + {} blocks, {} samples per token", modality,
                     info.config.codebook_size, info.config.code_dim, info.config.dim, info.config.num_layers,
                     info.config.num_layers, info.config.patch_size);
}

void export_official_vqvae(const std::string& tokenizer, const std::string& out) {
  const TrainedTokenizer t = load_trained_tokenizer(tokenizer, c10::Device(c10::kCPU));
  models::SequenceVqVae& vq = vqvae_of(t.tokenizer, tokenizer);
  const auto& c = vq.options().config;
  EGOM2P_CHECK(c.layout == "official", UsageError,
               "{}: a tokenizer of layout {}; the official code builds only its own network "
               "(tokenizer.layout official)",
               tokenizer, c.layout);
  const std::string domain = t.modality->name();
  const std::string kind = domain == "cam" ? "CamTransformer" : "GazeTransformer";
  PickleValue state = make_state_dict(models::official_vqvae_state(vq));
  // Every field run_training_vqvae.get_model reads, at the official configs' values.
  const PickleValue args = make_namespace(
      {{"domain", PickleValue::string(domain)},
       {"encoder_type", PickleValue::string(kind)},
       {"decoder_type", PickleValue::string(kind)},
       {"num_frames", PickleValue::integer(vq.options().frames)},
       {"post_mlp", PickleValue::boolean(true)},
       {"codebook_size", PickleValue::integer(c.codebook_size)},
       {"latent_dim", PickleValue::integer(c.code_dim)},
       {"norm_codes", PickleValue::boolean(true)},
       {"norm_latents", PickleValue::boolean(false)},
       {"quantizer_type", PickleValue::string("lucid")},
       {"num_codebooks", PickleValue::integer(1)},
       {"temporal_downsampling", PickleValue::integer(c.patch_size)},
       {"code_replacement_policy", PickleValue::string("batch_random")},
       {"commitment_weight", PickleValue::real(1.0)},
       {"quantizer_ema_decay", PickleValue::real(0.99)},
       {"kmeans_init", PickleValue::boolean(false)},
       {"mask_value", PickleValue()},
       {"full_ckpt", PickleValue()},
       {"encoder_ckpt", PickleValue()},
       {"freeze_enc", PickleValue::boolean(false)},
       {"out_conv", PickleValue::boolean(false)},
       {"init_weights", PickleValue::boolean(false)},
       {"input_size_min", PickleValue::integer(224)},
       {"input_size_max", PickleValue::integer(224)},
       {"batch_size", PickleValue::integer(128)},
       {"tubelet_size",
        PickleValue::list({PickleValue::integer(2), PickleValue::integer(16), PickleValue::integer(16)})}});
  PickleValue root = PickleValue::dict();
  root.set_item(PickleValue::string("model"), state);
  root.set_item(PickleValue::string("args"), args);
  write_torch_file(out, root);
}

at::Tensor official_token_array(const Modality& modality, const at::Tensor& tokens) {
  const TokenLayout layout = modality.layout();
  return tokens.reshape(layout.grid).to(modality.kind() == ModalityKind::kVideo ? at::kInt : at::kLong).contiguous();
}

at::Tensor read_token_file(const std::string& path, const Modality& modality) {
  const at::Tensor t = read_array_file(path);
  const TokenLayout layout = modality.layout();
  EGOM2P_CHECK(!at::isFloatingType(t.scalar_type()) && t.scalar_type() != at::kBool, DataError,
               "{}: tokens of type {} (expected integer ids)", path, c10::toString(t.scalar_type()));
  EGOM2P_CHECK(t.numel() == layout.num_tokens(), DataError, "{}: {} ids of shape [{}], {} has {} token positions ({})",
               path, t.numel(), fmt::join(t.sizes(), ", "), modality.name(), layout.num_tokens(), layout.grid_string());
  const at::Tensor ids = t.reshape({-1}).to(at::kLong);
  const at::Tensor outside = ((ids < 0) | (ids >= layout.codebook_size)).nonzero();
  if (outside.numel() > 0) {
    const int64_t i = outside[0][0].item<int64_t>();
    throw DataError(fmt::format("{}: id {} at position {} is outside the {} vocabulary (0 to {})", path,
                                ids[i].item<int64_t>(), i, modality.name(), layout.codebook_size - 1));
  }
  return ids;
}

namespace {

// The modality of a tokenizer folder whose network is Cosmos (null for any other tokenizer).
const models::VideoModalityBase* cosmos_modality(const Config& config) {
  const auto* video = dynamic_cast<const models::VideoModalityBase*>(&tokenizer_modality(config));
  return video && video->tokenizer_config().network == "cosmos" ? video : nullptr;
}

// The settings that rebuild a Cosmos tokenizer for clips of another length or size (the weights
// do not depend on them); none when the clip is the configured one.
std::vector<std::string> size_overrides(const models::VideoModalityBase& video, int64_t frames, int64_t height,
                                        int64_t width) {
  const SignalShape shape = video.signal();
  if (frames == shape.num_frames && height == shape.height && width == shape.width) return {};
  const std::string m = "modalities." + video.name() + ".";
  return {fmt::format("{}frames={}", m, frames), fmt::format("{}height={}", m, height),
          fmt::format("{}width={}", m, width)};
}

// A Cosmos tokenizer takes a clip at its own length and size, as the official pipeline does.
TrainedTokenizer tokenizer_for_footage(const std::string& tokenizer, const std::string& input) {
  const Config config = load_tokenizer_config(tokenizer);
  const models::VideoModalityBase* cosmos = cosmos_modality(config);
  if (!cosmos) return load_trained_tokenizer(tokenizer, c10::Device(c10::kCPU));
  const FootageSize size = footage_size(input);
  return load_trained_tokenizer(tokenizer, c10::Device(c10::kCPU),
                                size_overrides(*cosmos, size.frames, size.height, size.width));
}

// For a Cosmos tokenizer, one built for the size a token array [t, h, w] implies (frames: the
// configured clip's when its grid has t latent frames, else the (t - 1) * compression frames the
// official decode keeps).
TrainedTokenizer tokenizer_for_tokens(const std::string& tokenizer, const std::string& tokens) {
  const Config config = load_tokenizer_config(tokenizer);
  const models::VideoModalityBase* cosmos = cosmos_modality(config);
  const at::Tensor a = read_array_file(tokens);
  if (!cosmos || a.dim() != 3 || a.sizes() == at::IntArrayRef(cosmos->layout().grid))
    return load_trained_tokenizer(tokenizer, c10::Device(c10::kCPU));
  const auto& c = cosmos->tokenizer_config();
  const int64_t frames = a.size(0) == cosmos->layout().grid[0]
                             ? cosmos->signal().num_frames
                             : std::max<int64_t>(1, (a.size(0) - 1) * c.temporal_compression);
  return load_trained_tokenizer(
      tokenizer, c10::Device(c10::kCPU),
      size_overrides(*cosmos, frames, a.size(1) * c.spatial_compression, a.size(2) * c.spatial_compression));
}

// Decoded video as the official pipeline writes it: uint8 frames [T, H, W, 3] in a .npy, or a video.
std::string write_video_frames(const TrainedTokenizer& t, const at::Tensor& ids, const std::string& out) {
  at::Tensor frames;
  if (auto* cosmos = dynamic_cast<models::CosmosTokenizer*>(t.tokenizer.get())) {
    frames = cosmos->decode_frames(ids.unsqueeze(0))[0];
  } else {
    const at::Tensor video = t.tokenizer->decode(ids.unsqueeze(0));
    frames = models::cosmos_uint8_frames(video.size(2) == 1 ? video.expand({-1, -1, 3, -1, -1}) : video)[0];
  }
  if (fs::path(out).extension() == ".npy") {
    write_npy(out, frames);
  } else {
    std::vector<cv::Mat> images;
    for (int64_t i = 0; i < frames.size(0); ++i)
      images.push_back(
          cv::Mat(static_cast<int>(frames.size(1)), static_cast<int>(frames.size(2)), CV_8UC3, frames[i].data_ptr())
              .clone());
    data::VideoEncodeOptions o;
    o.fps = 8.0;
    o.full_chroma = true;
    data::write_video(out, images, o);
  }
  return fmt::format("{} [{}] uint8 frames", t.modality->name(), fmt::join(frames.sizes(), ", "));
}

}  // namespace

std::string encode_file(const std::string& tokenizer, const std::string& input, const std::string& out,
                        const FootageOptions& options) {
  EGOM2P_CHECK(fs::exists(input), IoError, "{}: no such file", input);
  const TrainedTokenizer t = tokenizer_for_footage(tokenizer, input);
  const ClipSignal s = t.modality->read_footage(input, options);
  torch::NoGradGuard no_grad;
  const at::Tensor tokens = t.tokenizer->encode(s.values.unsqueeze(0), s.valid.unsqueeze(0))[0];
  write_npz(out, {{"arr_0", official_token_array(*t.modality, tokens)}});
  const int64_t invalid = s.valid.numel() - s.valid.sum().item<int64_t>();
  return fmt::format("{} -> {} ({} {} tokens{})", input, out, tokens.numel(), t.modality->name(),
                     invalid ? fmt::format("; {} invalid samples masked", invalid) : "");
}

std::string decode_file(const std::string& tokenizer, const std::string& input, const std::string& out) {
  EGOM2P_CHECK(fs::exists(input), IoError, "{}: no such file", input);
  const TrainedTokenizer t = tokenizer_for_tokens(tokenizer, input);
  const at::Tensor ids = read_token_file(input, *t.modality);
  torch::NoGradGuard no_grad;
  if (t.modality->kind() == ModalityKind::kVideo)
    return fmt::format("{} -> {} ({})", input, out, write_video_frames(t, ids, out));
  const at::Tensor values = t.tokenizer->decode(ids.unsqueeze(0))[0].to(at::kFloat).contiguous();
  write_npy(out, values);
  return fmt::format("{} -> {} ({} [{}])", input, out, t.modality->name(), fmt::join(values.sizes(), ", "));
}

}  // namespace egom2p::pipeline
