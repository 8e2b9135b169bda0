#pragma once
// What `tokenizer train / eval` and `tokenize` share: the `tokenizer:` config section (which
// modality, which clips) and loading a trained tokenizer from its config or run folder.

#include "framework/config/config.h"
#include "framework/config/config_visitor.h"
#include "framework/tokens/token_store.h"

#include <c10/core/Device.h>

#include <memory>
#include <string>
#include <vector>

namespace egom2p {
class Modality;
class Tokenizer;
}  // namespace egom2p

namespace egom2p::pipeline {

/// `tokenizer:` — what a tokenizer is trained and evaluated on.
struct TokenizerDataConfig {
  std::string modality;               // whose tokenizer (a registered modality); no default
  std::string clips = "runs/clips";   // clip store root
  std::vector<std::string> datasets;  // empty: all
  std::string train_split = "train";
  std::string val_split = "val";
  std::string train_precision = "fp32";  // fp32 | bf16 (CPU autocast of the training forward)
  int64_t val_max_clips = 0;             // validation clips while training, evenly spaced; 0 = all
  void visit(ConfigVisitor& v);
};

/// Name of the resolved config `tokenizer train` writes beside its weights.
inline constexpr const char* kTokenizerConfigFile = "config.yaml";
inline constexpr const char* kTokenizerWeightsFile = "tokenizer.pt";

/// A tokenizer ready to encode, with the config that built it (which owns its modality).
struct TrainedTokenizer {
  std::unique_ptr<Config> config;
  const Modality* modality = nullptr;
  std::shared_ptr<Tokenizer> tokenizer;
  std::vector<std::string> files;  // what its weights are (tokenizer.pt, or a TorchScript pair)
  std::string id;                  // "crc32c:<hex>" of those files' bytes
};

/// The resolved config of a tokenizer run folder or config file (what load_trained_tokenizer
/// builds from), without building the tokenizer or reading its weights.
Config load_tokenizer_config(const std::string& entry, const std::vector<std::string>& overrides = {});
/// The modality a tokenizer config is for (its `tokenizer.modality`; UsageError when not set).
const std::string& tokenizer_modality_name(const Config& config);
const Modality& tokenizer_modality(const Config& config);

/// `entry` is a tokenizer run folder (`out` of tokenizer train: config.yaml + tokenizer.pt) or a
/// tokenizer config file (weights in its `out`). Errors name the folder or file. `overrides`
/// (key=value) change its config before the tokenizer is built (a video tokenizer for another
/// clip size: the weights do not depend on it).
TrainedTokenizer load_trained_tokenizer(const std::string& entry, c10::Device device,
                                        const std::vector<std::string>& overrides = {});

/// The tokenizer run folder or config file a manifest entry was made with (its weights' folder).
std::string tokenizer_entry(const TokenModalityInfo& info);

/// The tokenizer a manifest entry names, which must still be the one that made its tokens: else a
/// DataError "<entry>: the <name> tokenizer is <id> now, but <made_with> <old id>; <remedy>".
TrainedTokenizer load_manifest_tokenizer(const TokenModalityInfo& info, c10::Device device,
                                         const std::string& made_with, const std::string& remedy);

}  // namespace egom2p::pipeline
