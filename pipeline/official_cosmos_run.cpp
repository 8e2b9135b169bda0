#include "pipeline/official_cosmos_run.h"

#include <torch/torch.h>

#include <filesystem>

#include "data/footage.h"
#include "framework/config/config.h"
#include "framework/io/atomic_write.h"
#include "framework/io/module_io.h"
#include "framework/io/npy_file.h"
#include "framework/io/torchscript_archive.h"
#include "framework/runtime/error.h"
#include "models/official_cosmos.h"
#include "pipeline/tokenizer_setup.h"

namespace egom2p::pipeline {
namespace fs = std::filesystem;
namespace {

std::string list(const std::vector<int64_t>& v) { return fmt::format("[{}]", fmt::join(v, ", ")); }

std::vector<std::string> cosmos_overrides(const models::OfficialCosmos& info, const CosmosImportOptions& o) {
  const auto& c = info.config;
  const std::string t = "modalities." + o.modality + ".tokenizer.";
  return {"profile=base",
          "out=" + o.out,
          "tokenizer.modality=" + o.modality,
          "tokenizer.clips=" + o.encoder,  // what it was made from: no clip store
          t + "network=cosmos",
          fmt::format("{}input_channels={}", t, info.in_channels),
          fmt::format("{}channels={}", t, c.channels),
          fmt::format("{}channel_mult={}", t, list(c.channel_mult)),
          fmt::format("{}encoder_blocks={}", t, c.encoder_blocks),
          fmt::format("{}decoder_blocks={}", t, c.decoder_blocks),
          fmt::format("{}z_channels={}", t, c.z_channels),
          fmt::format("{}attention_resolutions={}", t, list(c.attention_resolutions)),
          fmt::format("{}resolution={}", t, c.resolution),
          fmt::format("{}patch_size={}", t, c.patch_size),
          fmt::format("{}spatial_compression={}", t, c.spatial_compression),
          fmt::format("{}temporal_compression={}", t, c.temporal_compression),
          fmt::format("{}fsq_levels={}", t, list(c.fsq_levels))};
}

}  // namespace

std::string import_official_cosmos(const CosmosImportOptions& o) {
  for (const std::string& f : {o.encoder, o.decoder})
    EGOM2P_CHECK(fs::is_regular_file(f), IoError, "{}: no such TorchScript file", f);
  const ScriptArchive enc = read_script_archive(o.encoder);
  const ScriptArchive dec = read_script_archive(o.decoder);
  const models::OfficialCosmos info =
      models::describe_official_cosmos(enc, dec, o.spatial_compression, o.temporal_compression);
  EGOM2P_CHECK(info.in_channels == 3, DataError,
               "{}: a network of {} input channels; the released DV tokenizers take 3", o.encoder, info.in_channels);
  Config config = load_config("", cosmos_overrides(info, o));
  const std::shared_ptr<Tokenizer> tokenizer = config.modality(o.modality).make_tokenizer();
  auto* cosmos = dynamic_cast<models::CosmosTokenizer*>(tokenizer.get());
  EGOM2P_CHECK(cosmos, UsageError, "{}: not a video modality (import cosmos takes rgb or depth)", o.modality);
  models::load_official_cosmos_state(*cosmos, enc, dec);
  AtomicDir dir(o.out);
  save_module(*tokenizer, (dir.temp_path() / kTokenizerWeightsFile).string());
  write_file_atomic(dir.temp_path() / kTokenizerConfigFile, config.dump());
  dir.commit();
  const auto& c = info.config;
  return fmt::format(
      "{} tokenizer: Cosmos DV{}x{}x{}, {} codes (FSQ {}), base width {} x {}, {} blocks, {:.1f}M + {:.1f}M parameters",
      o.modality, c.temporal_compression, c.spatial_compression, c.spatial_compression, c.codebook_size(),
      list(c.fsq_levels), c.channels, list(c.channel_mult), c.encoder_blocks,
      static_cast<double>(info.encoder_parameters) / 1e6, static_cast<double>(info.decoder_parameters) / 1e6);
}

FootageSize footage_size(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".npy" || ext == ".npz") {  // frames or a depth array: [T, H, W] or [T, H, W, C]
    const at::Tensor a = read_array_file(path);
    EGOM2P_CHECK(a.dim() == 3 || a.dim() == 4, DataError,
                 "{}: expected an array [T, H, W] or [T, H, W, C], got {} dims", path, a.dim());
    return {a.size(0), a.size(1), a.size(2)};
  }
  const std::vector<cv::Mat> frames = data::read_footage(path, data::PixelLayout::kRgb8);
  return {static_cast<int64_t>(frames.size()), frames[0].rows, frames[0].cols};
}

}  // namespace egom2p::pipeline
