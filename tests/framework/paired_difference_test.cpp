// The paired comparison eval prints under each benchmark table.
#include "framework/error.h"
#include "framework/paired_difference.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace egom2p;

TEST_CASE("paired difference: mean and 95 % interval of b - a by hand", "[unit][stats]") {
  // Differences 1, 0, 2, 0: mean 0.75, sample variance 2.75 / 3, half width 1.96 sqrt(var / 4).
  const PairedDifference d = paired_difference({1, 2, 3, 4}, {2, 2, 5, 4});
  CHECK(d.n == 4);
  CHECK(d.mean == Approx(0.75));
  CHECK(d.half_width == Approx(1.96 * std::sqrt(2.75 / 3 / 4)));
  CHECK_FALSE(d.significant());  // 0.75 +- 0.94 straddles 0
  const PairedDifference up = paired_difference({1, 2, 3, 4}, {2, 3.1, 3.9, 5});
  CHECK(up.mean == Approx(1.0));
  CHECK(up.significant());
  const PairedDifference down = paired_difference({2, 3.1, 3.9, 5}, {1, 2, 3, 4});
  CHECK(down.mean == Approx(-1.0));
  CHECK(down.significant());
  CHECK(paired_difference({1, 2}, {1, 2}, 1.0).half_width == 0.0);
}

TEST_CASE("paired difference: NaN pairs are skipped, a single pair has no interval, bad lengths throw", "[unit][stats]") {
  const PairedDifference d = paired_difference({1, NAN, 3}, {2, 5, 4});
  CHECK(d.n == 2);
  CHECK(d.mean == Approx(1.0));
  CHECK(d.half_width == 0.0);  // both differences are 1
  const PairedDifference one = paired_difference({1}, {3});
  CHECK(one.mean == Approx(2.0));
  CHECK_FALSE(one.significant());
  CHECK(std::isnan(paired_difference({NAN}, {1}).mean));
  CHECK_THROWS_AS(paired_difference({1, 2}, {1}), UsageError);
  CHECK_THROWS_AS(paired_difference({}, {}), UsageError);
}
