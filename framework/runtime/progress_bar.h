#pragma once
// A progress bar with rate and ETA on stderr (STYLE 2, Logging). On a terminal it redraws one
// line at most 10 times a second; otherwise (CI logs, pipes) it prints a plain line at every
// 10 % and at least every 30 s, so logs stay short and readable.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>

namespace egom2p {

struct ProgressBarOptions {
  std::string label = "progress";  // "<stage>" shown first
  std::string unit = "it";         // what one step counts ("clips", "steps")
  FILE* stream = stderr;
  int tty = -1;                   // 1 = redraw in place, 0 = plain lines, -1 = ask isatty(stream)
  std::function<double()> clock;  // seconds; default steady_clock (tests inject one)
};

class ProgressBar {
 public:
  ProgressBar(int64_t total, ProgressBarOptions options = {});
  ~ProgressBar();  // finishes the line if finish() was not called

  /// Advances by n steps; `postfix` is shown after the rate ("loss 1.23").
  void advance(int64_t n = 1, const std::string& postfix = {});
  /// Final line with the total time and mean rate.
  void finish();

  int64_t done() const { return done_; }
  /// "label: 45/100 [45%] 12.3 it/s ETA 0:04 postfix" (what a draw prints, without newline).
  std::string render() const;

 private:
  double now() const;
  void draw(bool final);

  int64_t total_;
  int64_t done_ = 0;
  ProgressBarOptions options_;
  bool tty_;
  bool finished_ = false;
  double start_;
  double last_draw_;
  int64_t last_decile_ = 0;
  std::string postfix_;
};

/// "1:02:03" or "4:05" for a duration in seconds.
std::string format_duration(double seconds);

}  // namespace egom2p
