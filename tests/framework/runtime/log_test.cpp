#include "framework/runtime/log.h"

#include <catch2/catch.hpp>

#include <string>
#include <vector>

using namespace egom2p;

namespace {

// Captures log lines for the scope; restores stderr and the level after.
struct CapturedLog {
  CapturedLog() : saved(log::level()) {
    log::set_sink([this](log::Level l, std::string_view m) { lines.emplace_back(l, m); });
  }
  ~CapturedLog() {
    log::set_sink({});
    log::set_level(saved);
  }
  log::Level saved;
  std::vector<std::pair<log::Level, std::string>> lines;
};

int g_evaluations = 0;
int counted() { return ++g_evaluations; }

}  // namespace

TEST_CASE("log: levels filter messages, fmt formats them", "[framework][log]") {
  CapturedLog cap;
  log::set_level(log::Level::kWarn);
  log::info("train: step {}", 1);
  log::warn("curate: skipped {} recordings", 2);
  log::error("always {}", "shown");
  REQUIRE(cap.lines.size() == 2);
  CHECK(cap.lines[0].first == log::Level::kWarn);
  CHECK(cap.lines[0].second == "curate: skipped 2 recordings");
  CHECK(cap.lines[1].second == "always shown");
}

TEST_CASE("log: debug arguments are not evaluated below the threshold", "[framework][log]") {
  CapturedLog cap;
  g_evaluations = 0;
  log::set_level(log::Level::kInfo);
  EGOM2P_DEBUG("value {}", counted());
  CHECK(g_evaluations == 0);
  CHECK(cap.lines.empty());
  log::set_level(log::Level::kDebug);
  EGOM2P_DEBUG("value {}", counted());
  CHECK(g_evaluations == 1);
  REQUIRE(cap.lines.size() == 1);
  CHECK(cap.lines[0].second == "value 1");
}
