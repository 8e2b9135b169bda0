#include "framework/runtime/error.h"

namespace egom2p {

std::string SourceLocation::to_string() const {
  if (line <= 0) return file;
  return fmt::format("{}:{}:{}", file, line, column);
}

ConfigError::ConfigError(SourceLocation where, std::string key, std::string message)
    : Error(fmt::format("{}: {}: {}", where.to_string(), key.empty() ? "<root>" : key, message)),
      where_(std::move(where)),
      key_(std::move(key)),
      message_(std::move(message)) {}

}  // namespace egom2p
