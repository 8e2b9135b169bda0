#include "framework/tokens/token_corpus.h"

#include "framework/runtime/error.h"
#include "framework/tokens/token_database.h"
#include "framework/tokens/wds_source.h"

#include <filesystem>

namespace egom2p {

std::unique_ptr<TokenCorpus> open_token_corpus(const std::string& path, const std::string& split,
                                               const std::vector<TokenModalityInfo>& modalities) {
  if (std::filesystem::exists(manifest_path(path)) || !std::filesystem::is_directory(path))
    return std::make_unique<TokenDatabase>(path, split);  // a missing path: the database's error
  return std::make_unique<WdsTokenSource>(path, split, modalities);
}

}  // namespace egom2p
