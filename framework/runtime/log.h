#pragma once
// Process-wide logger (the only global; STYLE 2). Logs go to stderr, results to stdout.

#include <fmt/format.h>

#include <functional>
#include <string_view>

namespace egom2p::log {

enum class Level { kError = 0, kWarn = 1, kInfo = 2, kDebug = 3 };

void set_level(Level level);
Level level();
inline bool enabled(Level l) { return static_cast<int>(l) <= static_cast<int>(level()); }

/// Replaces the stderr sink (tests capture messages); an empty function restores stderr.
using Sink = std::function<void(Level, std::string_view)>;
void set_sink(Sink sink);

void write(Level level, std::string_view message);

template <class... A>
void error(fmt::format_string<A...> f, A&&... args) {
  write(Level::kError, fmt::format(f, std::forward<A>(args)...));
}
template <class... A>
void warn(fmt::format_string<A...> f, A&&... args) {
  if (enabled(Level::kWarn)) write(Level::kWarn, fmt::format(f, std::forward<A>(args)...));
}
template <class... A>
void info(fmt::format_string<A...> f, A&&... args) {
  if (enabled(Level::kInfo)) write(Level::kInfo, fmt::format(f, std::forward<A>(args)...));
}

}  // namespace egom2p::log

/// Debug logging whose arguments are not evaluated below the debug threshold.
#define EGOM2P_DEBUG(...)                                                           \
  do {                                                                              \
    if (::egom2p::log::enabled(::egom2p::log::Level::kDebug))                       \
      ::egom2p::log::write(::egom2p::log::Level::kDebug, fmt::format(__VA_ARGS__)); \
  } while (false)
