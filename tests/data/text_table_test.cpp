#include "data/text_table.h"
#include "framework/runtime/error.h"
#include "tests/test_support.h"

#include <cmath>

using namespace egom2p;
using namespace egom2p::data;
using egom2p::test::TempDir;
using egom2p::test::write_text;

TEST_CASE("read_text_table: a real TUM trajectory", "[data][text_table][realdata]") {
  // TUM RGB-D fr1/xyz ground truth (CC BY 4.0): "# timestamp tx ty tz qx qy qz qw", 100 Hz.
  const std::string path = test::realdata("trajectories/tum_fr1_xyz_groundtruth.txt");
  if (path.empty()) return;
  TextTableOptions o;
  o.has_header = false;
  o.min_columns = 8;
  const TextTable t = read_text_table(path, o);
  CHECK(t.num_rows() == 3000);
  for (const auto& r : t.rows) REQUIRE(r.size() == 8);
  for (int64_t i = 1; i < t.num_rows(); ++i) REQUIRE(t.rows[i][0] > t.rows[i - 1][0]);
  // Hamilton quaternions are unit length.
  const auto& r = t.rows[1234];
  CHECK(std::sqrt(r[4] * r[4] + r[5] * r[5] + r[6] * r[6] + r[7] * r[7]) == Approx(1).margin(1e-3));
  CHECK(t.lines.front() == 4);  // three comment lines come first
}

TEST_CASE("read_text_table: CSV with a header, by column name", "[data][text_table]") {
  TempDir dir;
  write_text(dir / "gaze.csv", "t,x,y,valid\n0,0.5,0.25,1\n0.0333,nan,nan,0\n");
  const TextTable t = read_text_table((dir / "gaze.csv").string());
  CHECK(t.columns == std::vector<std::string>{"t", "x", "y", "valid"});
  CHECK(t.column("y")[0] == Approx(0.25));
  CHECK(std::isnan(t.column("x")[1]));
  try {
    t.column("z");
    FAIL("no error");
  } catch (const DataError& e) {
    CHECK_THAT(e.what(), Catch::Contains("gaze.csv: missing column 'z'; the header has: t, x, y, valid"));
  }
}

TEST_CASE("read_text_table: bad rows name the file and line", "[data][text_table]") {
  TempDir dir;
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"t,x,y\n0,1,2\n1,2\n", "bad.csv:3: 2 cells, expected 3"},
      {"t,x,y\n0,1,2,3\n", "bad.csv:2: 4 cells, but the header names 3 columns"},
      {"t,x,y\n0,one,2\n", "bad.csv:2: column 2 ('x'): 'one' is not a number"},
  };
  for (const auto& c : cases) {
    write_text(dir / "bad.csv", c.text);
    INFO(c.text);
    try {
      read_text_table((dir / "bad.csv").string());
      FAIL("no error");
    } catch (const DataError& e) {
      CHECK_THAT(e.what(), Catch::Contains(c.expected));
    }
  }
  CHECK_THROWS_AS(read_text_table((dir / "missing.csv").string()), IoError);
}
