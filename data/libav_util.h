#pragma once
// Shared helpers of the FFmpeg wrappers (internal to data/): error strings and a log hook that
// keeps FFmpeg's own diagnostics off stderr but remembers the last one for our error messages.

#include <string>

namespace egom2p::data::libav {

/// Installs the log hook once (idempotent, thread-safe).
void init();
/// av_err2str as a std::string.
std::string error_string(int errnum);
/// The last error-level message FFmpeg logged on this thread ("" if none), then forgets it.
std::string take_last_log();
/// " (FFmpeg: <message>)" or "" — appended to our error messages.
std::string log_suffix();

}  // namespace egom2p::data::libav
