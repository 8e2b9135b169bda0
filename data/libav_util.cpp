#include "data/libav_util.h"

#include "framework/runtime/log.h"

extern "C" {
#include <libavutil/error.h>
#include <libavutil/log.h>
}

#include <cstdio>
#include <mutex>

namespace egom2p::data::libav {
namespace {

thread_local std::string last_log;

void log_hook(void* avcl, int level, const char* format, va_list args) {
  if (level > AV_LOG_ERROR) return;  // warnings and chatter: dropped
  char line[1024];
  int prefix = 1;
  av_log_format_line(avcl, level, format, args, line, sizeof(line), &prefix);
  std::string message(line);
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  if (message.empty()) return;
  last_log = message;
  EGOM2P_DEBUG("ffmpeg: {}", message);
}

}  // namespace

void init() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_callback(log_hook); });
}

std::string error_string(int errnum) {
  char buffer[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(errnum, buffer, sizeof(buffer));
  return buffer;
}

std::string take_last_log() {
  std::string message;
  message.swap(last_log);
  return message;
}

std::string log_suffix() {
  std::string message = take_last_log();
  return message.empty() ? "" : " (FFmpeg: " + message + ")";
}

}  // namespace egom2p::data::libav
