#include "framework/runtime/progress_bar.h"

#include <catch2/catch.hpp>

#include <cstdio>
#include <sstream>
#include <vector>

using namespace egom2p;

namespace {

std::vector<std::string> lines_of(FILE* f) {
  std::rewind(f);
  std::vector<std::string> lines;
  char buf[512];
  while (std::fgets(buf, sizeof buf, f)) {
    std::string s(buf);
    if (!s.empty() && s.back() == '\n') s.pop_back();
    lines.push_back(s);
  }
  return lines;
}

}  // namespace

TEST_CASE("format_duration: minutes and hours", "[framework][progress]") {
  CHECK(format_duration(0) == "0:00");
  CHECK(format_duration(65) == "1:05");
  CHECK(format_duration(3725) == "1:02:05");
  CHECK(format_duration(-1) == "?");
}

TEST_CASE("ProgressBar: plain lines at every 10% with rate and ETA", "[framework][progress]") {
  FILE* f = std::tmpfile();
  REQUIRE(f);
  double t = 0;
  {
    ProgressBarOptions o;
    o.label = "curate";
    o.unit = "clips";
    o.stream = f;
    o.tty = 0;
    o.clock = [&t] { return t; };
    ProgressBar bar(100, o);
    for (int i = 0; i < 100; ++i) {
      t += 0.5;  // 2 clips/s
      bar.advance(1, "ok");
    }
    CHECK(bar.done() == 100);
  }  // destructor finishes
  const auto lines = lines_of(f);
  std::fclose(f);
  REQUIRE(lines.size() == 11);  // 10 %, 20 %, ..., 100 %, then the final line
  CHECK(lines[0] == "curate: 10/100 [ 10%] 2 clips/s ETA 0:45 ok");
  CHECK(lines[4] == "curate: 50/100 [ 50%] 2 clips/s ETA 0:25 ok");
  CHECK(lines.back() == "curate: 100/100 [100%] 2 clips/s in 0:50 ok");
}

TEST_CASE("ProgressBar: a terminal redraws at most 10 times a second", "[framework][progress]") {
  FILE* f = std::tmpfile();
  double t = 0;
  {
    ProgressBarOptions o;
    o.stream = f;
    o.tty = 1;
    o.clock = [&t] { return t; };
    ProgressBar bar(1000, o);
    for (int i = 0; i < 1000; ++i) {
      t += 0.001;  // 1 s in all
      bar.advance();
    }
    bar.finish();
  }
  std::rewind(f);
  int redraws = 0;
  for (int c; (c = std::fgetc(f)) != EOF;) redraws += c == '\r';
  std::fclose(f);
  CHECK(redraws >= 10);
  CHECK(redraws <= 13);  // ~1 s at 10 Hz, plus the first and the final draw
}
