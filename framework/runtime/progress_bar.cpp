#include "framework/runtime/progress_bar.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace egom2p {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto s = static_cast<int64_t>(std::llround(seconds));
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}

ProgressBar::ProgressBar(int64_t total, ProgressBarOptions options)
    : total_(std::max<int64_t>(total, 0)), options_(std::move(options)) {
  tty_ = options_.tty >= 0 ? options_.tty == 1 : isatty(fileno(options_.stream)) == 1;
  start_ = now();
  last_draw_ = start_ - 1;  // a terminal draws at the first step; plain lines wait for 10 %
}

ProgressBar::~ProgressBar() {
  if (!finished_) finish();
}

double ProgressBar::now() const {
  if (options_.clock) return options_.clock();
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

std::string ProgressBar::render() const {
  const double elapsed = now() - start_;
  const double rate = elapsed > 0 ? done_ / elapsed : 0;
  std::string line = fmt::format("{}: {}/{}", options_.label, done_, total_);
  if (total_ > 0) line += fmt::format(" [{:3.0f}%]", 100.0 * done_ / total_);
  line += fmt::format(" {:.3g} {}/s", rate, options_.unit);
  if (finished_) {
    line += " in " + format_duration(elapsed);
  } else if (rate > 0 && total_ > 0) {
    line += " ETA " + format_duration((total_ - done_) / rate);
  }
  if (!postfix_.empty()) line += " " + postfix_;
  return line;
}

void ProgressBar::advance(int64_t n, const std::string& postfix) {
  done_ += n;
  if (!postfix.empty()) postfix_ = postfix;
  const double t = now();
  if (tty_) {
    if (t - last_draw_ >= 0.1) draw(false);
    return;
  }
  const int64_t decile = total_ > 0 ? std::min<int64_t>(10, done_ * 10 / total_) : -1;
  if (decile > last_decile_ || t - last_draw_ >= 30) {
    last_decile_ = std::max(decile, last_decile_);
    draw(false);
  }
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  draw(true);
}

void ProgressBar::draw(bool final) {
  last_draw_ = now();
  const std::string line = render();
  if (tty_) {
    std::fprintf(options_.stream, "\r%s\033[K%s", line.c_str(), final ? "\n" : "");
  } else {
    std::fprintf(options_.stream, "%s\n", line.c_str());
  }
  std::fflush(options_.stream);
}

}  // namespace egom2p
