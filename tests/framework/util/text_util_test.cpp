#include "framework/util/text_util.h"

#include <catch2/catch.hpp>

using namespace egom2p;

TEST_CASE("edit_distance: insertions, deletions, substitutions, swaps", "[framework][text_util]") {
  CHECK(edit_distance("", "") == 0);
  CHECK(edit_distance("abc", "") == 3);
  CHECK(edit_distance("thread", "threads") == 1);
  CHECK(edit_distance("bacth", "batch") == 1);  // adjacent swap
  CHECK(edit_distance("kitten", "sitting") == 3);
}

TEST_CASE("did_you_mean: suggests only close names", "[framework][text_util]") {
  const std::vector<std::string> keys{"seed", "out", "runtime", "plugins", "modalities"};
  CHECK(did_you_mean("runtme", keys) == "; did you mean 'runtime'?");
  CHECK(did_you_mean("plugin", keys) == "; did you mean 'plugins'?");
  CHECK(did_you_mean("zzzzzz", keys).empty());
  CHECK(closest_match("z", {"t", "x"}).empty());
  CHECK(closest_match("ot", keys) == "out");
  CHECK(closest_match("xy", keys).empty());
  CHECK(join({"a", "b", "c"}, ", ") == "a, b, c");
}
