#include "pipeline/tokenizer_setup.h"

#include "framework/config/config_writer.h"
#include "framework/io/mapped_file.h"
#include "framework/io/module_io.h"
#include "framework/modality/modality.h"
#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "framework/util/crc32c.h"

#include <fmt/format.h>

#include <filesystem>

namespace egom2p::pipeline {
namespace fs = std::filesystem;

void TokenizerDataConfig::visit(ConfigVisitor& v) {
  v.key("modality", modality, "the modality whose tokenizer is trained (cam, gaze, rgb, depth, ...)");
  v.key("clips", clips, "clip store root (egom2p curate's out)").non_empty();
  v.key("datasets", datasets, "datasets of the store to use; empty = all");
  v.key("train_split", train_split, "split trained on").non_empty();
  v.key("val_split", val_split, "split validated and evaluated on").non_empty();
  v.key("train_precision", train_precision,
        "fp32 | bf16: the training forward under CPU bf16 autocast (fp32 weights, norms, softmax, losses)")
      .one_of({"fp32", "bf16"});
  v.key("val_max_clips", val_max_clips,
        "validation clips while training (evenly spaced over the split); 0 = all (tokenizer eval reports on its own)")
      .at_least(0);
}
EGOM2P_REGISTER_CONFIG_SECTION(TokenizerDataConfig, "tokenizer", "data of egom2p tokenizer train / eval");

namespace {

std::string tokenizer_config_file(const std::string& entry) {
  EGOM2P_CHECK(fs::exists(entry), IoError, "{}: no such tokenizer run folder or config file", entry);
  const std::string config_file = fs::is_directory(entry) ? (fs::path(entry) / kTokenizerConfigFile).string() : entry;
  EGOM2P_CHECK(fs::exists(config_file), IoError, "{}: a tokenizer run folder holds {} (written by tokenizer train)",
               entry, kTokenizerConfigFile);
  return config_file;
}

}  // namespace

Config load_tokenizer_config(const std::string& entry, const std::vector<std::string>& overrides) {
  return load_config(tokenizer_config_file(entry), overrides);
}

const std::string& tokenizer_modality_name(const Config& config) {
  const std::string& name = config.section<TokenizerDataConfig>("tokenizer").modality;
  EGOM2P_CHECK(!name.empty(), UsageError,
               "tokenizer.modality: not set (the modality whose tokenizer is trained, e.g. tokenizer.modality=gaze)");
  return name;
}

const Modality& tokenizer_modality(const Config& config) { return config.modality(tokenizer_modality_name(config)); }

TrainedTokenizer load_trained_tokenizer(const std::string& entry, c10::Device device,
                                        const std::vector<std::string>& overrides) {
  const std::string config_file = tokenizer_config_file(entry);
  const bool folder = fs::is_directory(entry);
  TrainedTokenizer t;
  t.config = std::make_unique<Config>(load_config(config_file, overrides));
  const std::string name = tokenizer_modality_name(*t.config);
  Modality& modality = t.config->modality(name);
  t.modality = &modality;
  t.tokenizer = modality.make_tokenizer();
  // The identity: the modality's settings (a TorchScript pair is named there) and the weights.
  // Only the keys that differ from the profile's defaults count, so a key added in a later
  // version (at the default that keeps the old behaviour) or an edited doc leaves existing
  // token databases valid.
  std::unique_ptr<Modality> defaults = ModalityRegistry::global().create(name);
  defaults->set_profile(parse_profile(t.config->profile));
  uint32_t crc =
      crc32c(fmt::format("profile: {}\n{}", t.config->profile,
                         ConfigWriter::changed_keys(ConfigWriter::write(modality), ConfigWriter::write(*defaults))));
  if (!t.tokenizer->parameters().empty()) {
    const std::string weights = ((folder ? fs::path(entry) : fs::path(t.config->out)) / kTokenizerWeightsFile).string();
    EGOM2P_CHECK(fs::exists(weights), IoError, "{}: no tokenizer weights (from {}; train it first)", weights,
                 config_file);
    load_module(*t.tokenizer, weights);
    crc = file_crc32c(weights, 0, fs::file_size(weights), crc);
    t.files.push_back(weights);
  } else {
    t.files.push_back(config_file);
  }
  t.tokenizer->to(device);
  t.tokenizer->eval();
  t.id = fmt::format("crc32c:{:08x}", crc);
  return t;
}

std::string tokenizer_entry(const TokenModalityInfo& info) {
  const fs::path p(info.tokenizer);
  return p.filename() == kTokenizerWeightsFile ? p.parent_path().string() : p.string();
}

TrainedTokenizer load_manifest_tokenizer(const TokenModalityInfo& info, c10::Device device,
                                         const std::string& made_with, const std::string& remedy) {
  TrainedTokenizer t = load_trained_tokenizer(tokenizer_entry(info), device);
  EGOM2P_CHECK(t.id == info.tokenizer_id, DataError, "{}: the {} tokenizer is {} now, but {} {}; {}",
               tokenizer_entry(info), info.name, t.id, made_with, info.tokenizer_id, remedy);
  return t;
}

}  // namespace egom2p::pipeline
