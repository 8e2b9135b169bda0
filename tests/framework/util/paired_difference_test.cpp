// The paired comparison eval prints under each benchmark table.
#include "framework/util/paired_difference.h"
#include "framework/runtime/error.h"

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

TEST_CASE("paired difference: NaN pairs are skipped, a single pair has no interval, bad lengths throw",
          "[unit][stats]") {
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

TEST_CASE("partners of other groups: another group's item, from half the list away, one group falls back",
          "[unit][stats]") {
  // Two recordings of three clips each: every clip gets a clip of the other recording, and the
  // search starts half the list (3) away.
  const std::vector<int64_t> p = partners_of_other_groups({"a", "a", "a", "b", "b", "b"});
  CHECK(p == std::vector<int64_t>{3, 4, 5, 0, 1, 2});
  // Uneven groups: the search walks on from half-way until the group differs.
  const std::vector<std::string> uneven{"a", "a", "a", "a", "b"};
  const std::vector<int64_t> q = partners_of_other_groups(uneven);
  REQUIRE(q.size() == 5);
  for (size_t i = 0; i < 4; ++i) CHECK(q[i] == 4);
  CHECK(q[4] == 2);  // 4 + 3 = 7 -> 2, already of group a
  // One group: another item all the same, never the item itself.
  const std::vector<int64_t> one = partners_of_other_groups({"a", "a", "a"});
  CHECK(one == std::vector<int64_t>{2, 0, 1});
  CHECK(partners_of_other_groups({"a", "b"}) == std::vector<int64_t>{1, 0});
  CHECK(partners_of_other_groups({"a"}).empty());
  CHECK(partners_of_other_groups({}).empty());
}
