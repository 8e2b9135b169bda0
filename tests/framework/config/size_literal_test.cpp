#include "framework/config/size_literal.h"

#include <catch2/catch.hpp>

using egom2p::parse_count;
using egom2p::parse_real;

TEST_CASE("parse_count: size literals and their rejections", "[framework][size_literal]") {
  struct Case {
    const char* text;
    int64_t value;
  };
  const Case good[] = {{"0", 0},
                       {"42", 42},
                       {"-3", -3},
                       {"50M", 50000000},
                       {"1.5B", 1500000000},
                       {"2k", 2000},
                       {"2K", 2000},
                       {"400B", 400000000000},
                       {"1e6", 1000000},
                       {"1.1B", 1100000000},
                       {"3T", 3000000000000},
                       {"10G", 10000000000}};
  for (const auto& c : good) {
    INFO(c.text);
    REQUIRE(parse_count(c.text).has_value());
    CHECK(*parse_count(c.text) == c.value);
  }
  for (const char* bad : {"", "M", "1.5", "1.2345k", "12X", "five", "1MB", "inf", "nan", "0x10", "1e30", "--1"}) {
    INFO(bad);
    CHECK_FALSE(parse_count(bad).has_value());
  }
}

TEST_CASE("parse_real: numbers with optional suffix", "[framework][size_literal]") {
  CHECK(*parse_real("2.5e-5") == Approx(2.5e-5));
  CHECK(*parse_real("10B") == Approx(1e10));
  CHECK(*parse_real("-0.5") == Approx(-0.5));
  CHECK_FALSE(parse_real("abc").has_value());
  CHECK_FALSE(parse_real("1.0.0").has_value());
  CHECK_FALSE(parse_real("nan").has_value());
}
