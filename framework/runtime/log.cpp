#include "framework/runtime/log.h"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace egom2p::log {
namespace {

std::atomic<int> g_level{static_cast<int>(Level::kInfo)};
std::mutex g_mutex;  // one line at a time from worker threads

Sink& sink() {
  static Sink s;
  return s;
}

const char* prefix(Level l) {
  switch (l) {
    case Level::kError:
      return "error: ";
    case Level::kWarn:
      return "warning: ";
    case Level::kDebug:
      return "debug: ";
    case Level::kInfo:
      break;
  }
  return "";
}

}  // namespace

void set_level(Level l) { g_level = static_cast<int>(l); }
Level level() { return static_cast<Level>(g_level.load()); }

void set_sink(Sink s) {
  std::lock_guard<std::mutex> lock(g_mutex);
  sink() = std::move(s);
}

void write(Level l, std::string_view message) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (sink()) {
    sink()(l, message);
    return;
  }
  std::fprintf(stderr, "%s%.*s\n", prefix(l), static_cast<int>(message.size()), message.data());
  std::fflush(stderr);
}

}  // namespace egom2p::log
