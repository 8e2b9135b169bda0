#pragma once
// Error hierarchy with context and exit codes (design.md §12). Only main() catches.

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace egom2p {

/// Process exit codes: 0 ok, 1 run-time failure, 2 usage/config error, 3 internal error.
enum class ExitCode : int { kOk = 0, kFailure = 1, kUsage = 2, kInternal = 3 };

/// Base of every user-facing error; what() is one line, suitable for "egom2p: error: <what>".
/// `file` / `line`: where the error is made (the compiler fills them in at the call); with
/// EGOM2P_ERROR_SITES naming a file, each error appends "file:line" to it, so that
/// scripts/error_coverage.sh can list the error paths no test feeds.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message, const char* file = __builtin_FILE(), int line = __builtin_LINE());
  virtual ExitCode exit_code() const { return ExitCode::kFailure; }
};

/// A wrong command line (unknown option value, bad --set path): exit 2.
class UsageError : public Error {
 public:
  using Error::Error;
  ExitCode exit_code() const override { return ExitCode::kUsage; }
};

/// Where a config value came from: a file position (1-based) or a --set override.
struct SourceLocation {
  std::string file;  // config file path, or "--set" for a command-line override
  int line = 0;      // 1-based; 0 = unknown (no position printed)
  int column = 0;    // 1-based
  std::string to_string() const;
};

/// A config mistake: "file:line:col: key: message", exit 2.
class ConfigError : public Error {
 public:
  ConfigError(SourceLocation where, std::string key, std::string message, const char* file = __builtin_FILE(),
              int line = __builtin_LINE());
  ExitCode exit_code() const override { return ExitCode::kUsage; }
  const SourceLocation& where() const { return where_; }
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string key_;
  std::string message_;
};

/// Bad input data (a clip, a recording, a shard): exit 1.
class DataError : public Error {
 public:
  using Error::Error;
};

/// A file system or codec failure (missing file, short write): exit 1.
class IoError : public Error {
 public:
  using Error::Error;
};

/// A collective of a multi-process run failed: another rank died, hung past the timeout or
/// disagrees (exit 1).
class DistributedError : public Error {
 public:
  using Error::Error;
};

}  // namespace egom2p

/// Throws `type` with a fmt-formatted message when `cond` is false (user mistakes only;
/// broken internal invariants use TORCH_CHECK / TORCH_INTERNAL_ASSERT).
#define EGOM2P_CHECK(cond, type, ...)                  \
  do {                                                 \
    if (!(cond)) throw type(fmt::format(__VA_ARGS__)); \
  } while (false)
