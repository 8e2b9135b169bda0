#pragma once
// Official EgoM2P checkpoints (checkpoint-main.pth of the release, or of the official training)
// as run folders of this project, and back: `egom2p import egom2p` and `egom2p export --format
// official`. An imported run folder holds config.yaml (the base profile with the checkpoint's
// architecture), model.pt, tokens/manifest.yaml (the modalities and their token layouts, no
// tokens) and official_args.yaml (the checkpoint's plain args, written back on export).

#include <string>

namespace egom2p::pipeline {

struct ImportReport {
  std::string model_name;
  int64_t parameters = 0;
  std::string modalities;  // "cam (30 x 256), ..."
};

/// Reads `checkpoint` (never executing anything from it) and writes the run folder `out`
/// atomically. DataError naming the file for a checkpoint that is not an official EgoM2P one.
/// `tokenizers` ("cam=DIR"): tokenizer folders the run decodes those modalities with (recorded in
/// its token manifest with their identity, as tokenize records them).
ImportReport import_official_egom2p(const std::string& checkpoint, const std::string& out,
                                    const std::vector<std::string>& overrides = {},
                                    const std::vector<std::string>& tokenizers = {});

/// Writes the run's model as an official checkpoint ({'model', 'args'}) that the official code's
/// load_state_dict(strict=True) takes. `model_name` overrides the official name (needed for a
/// width of no official size). UsageError for a layout the official code cannot build.
std::string export_official_egom2p(const std::string& run, const std::string& out, const std::string& model_name = "");

/// A freshly initialized model of the config's architecture for every modality it has (random
/// weights), as an official checkpoint: for timing a model of the official size, or as the
/// official code's starting point.
std::string export_initialized_official_egom2p(const std::string& config_file,
                                               const std::vector<std::string>& overrides, const std::string& out,
                                               const std::string& model_name = "");

}  // namespace egom2p::pipeline
