#include "framework/runtime/error.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>

namespace egom2p {
namespace {
// One write(2) of a short line with O_APPEND: whole lines also from parallel test processes.
void record_error_site(const char* file, int line) {
  static const char* const log_path = std::getenv("EGOM2P_ERROR_SITES");
  if (log_path == nullptr || *log_path == 0) return;
  const int fd = ::open(log_path, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return;
  const std::string entry = fmt::format("{}:{}\n", file, line);
  [[maybe_unused]] const ssize_t written = ::write(fd, entry.data(), entry.size());
  ::close(fd);
}
}  // namespace

Error::Error(const std::string& message, const char* file, int line) : std::runtime_error(message) {
  record_error_site(file, line);
}

std::string SourceLocation::to_string() const {
  if (line <= 0) return file;
  return fmt::format("{}:{}:{}", file, line, column);
}

ConfigError::ConfigError(SourceLocation where, std::string key, std::string message, const char* file, int line)
    : Error(fmt::format("{}: {}: {}", where.to_string(), key.empty() ? "<root>" : key, message), file, line),
      where_(std::move(where)),
      key_(std::move(key)),
      message_(std::move(message)) {}

}  // namespace egom2p
