#include "framework/clips/clip_store.h"
#include "framework/clips/stream_csv.h"
#include "framework/runtime/error.h"
#include "tests/test_support.h"

#include <cmath>
#include <limits>

using namespace egom2p;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {
ClipMeta sample_meta() {
  ClipMeta m;
  m.dataset = "synth";
  m.split = "train";
  m.clip_id = "rec0001_000003";
  m.source_recording = "rec0001";
  m.source_start_s = 6.0333333333333332;
  m.modalities["gaze"] = {"gaze.csv", 60, 30};
  m.modalities["depth"] = {"depth.mkv", 16, 8};
  m.intrinsics = PinholeIntrinsics{55.4256, 55.4256, 31.5, 31.5, 64, 64};
  m.params["depth"] = {{"inv_min", 0.125}, {"inv_max", 2.5}};
  return m;
}
}  // namespace

TEST_CASE("clip meta.yaml round-trips exactly and is validated", "[unit][clip]") {
  test::TempDir dir;
  const ClipMeta m = sample_meta();
  test::write_text(dir / "meta.yaml", format_clip_meta(m));
  const ClipMeta back = read_clip_meta(dir / "meta.yaml");
  CHECK(back.clip_id == m.clip_id);
  CHECK(back.source_start_s == m.source_start_s);
  CHECK(back.intrinsics->fx == m.intrinsics->fx);
  CHECK(back.intrinsics->width == 64);
  CHECK(back.params.at("depth").at("inv_max") == 2.5);
  CHECK(back.params.at("depth").at("inv_min") == 0.125);
  CHECK(back.params.size() == 1);
  CHECK(back.modalities.at("gaze").frames == 60);
  CHECK(back.modalities.at("depth").fps == 8);

  SECTION("a newer version is refused") {
    std::string text = format_clip_meta(m);
    text.replace(text.find("version: 1"), 10, "version: 7");
    test::write_text(dir / "meta.yaml", text);
    CHECK_THROWS_WITH(read_clip_meta(dir / "meta.yaml"), Contains("version") && Contains("newer egom2p"));
  }
  SECTION("an unknown key names its line") {
    test::write_text(dir / "meta.yaml", format_clip_meta(m) + "durations: 3\n");
    CHECK_THROWS_WITH(read_clip_meta(dir / "meta.yaml"),
                      Contains("meta.yaml:") && Contains("durations") && Contains("did you mean"));
  }
  SECTION("a missing parameter is named") {
    ClipMeta bad = m;
    bad.params.clear();
    CHECK_THROWS_WITH(bad.param("depth", "inv_min", "x"), Contains("x: meta.yaml: depth.inv_min missing"));
  }
  SECTION("parameters of a modality the clip lacks") {
    ClipMeta bad = m;
    bad.params["rgb"] = {{"gain", 1.0}};
    CHECK_THROWS_WITH(bad.validate("x/meta.yaml"), Contains("x/meta.yaml: rgb: parameters of 'rgb'"));
    bad.params.erase("rgb");
    bad.params["depth"]["inv_max"] = std::numeric_limits<double>::infinity();
    CHECK_THROWS_WITH(bad.validate("x/meta.yaml"), Contains("depth.inv_max: must be finite"));
  }
  SECTION("a parameter section that is not a mapping names its line") {
    std::string text = format_clip_meta(m);
    const size_t at = text.find("depth: {");
    text.replace(at, text.find('\n', at) - at, "depth: [1, 2]");
    test::write_text(dir / "meta.yaml", text);
    CHECK_THROWS_WITH(read_clip_meta(dir / "meta.yaml"),
                      Contains("meta.yaml:") && Contains("depth") && Contains("expected a mapping"));
  }
  SECTION("a bad number") {
    std::string text = format_clip_meta(m);
    text.replace(text.find("duration_s: 2"), 13, "duration_s: two");
    test::write_text(dir / "meta.yaml", text);
    CHECK_THROWS_WITH(read_clip_meta(dir / "meta.yaml"), Contains("duration_s") && Contains("'two'"));
  }
}

TEST_CASE("clips are written atomically and listed by dataset and split", "[unit][clip]") {
  test::TempDir dir;
  ClipStore store(dir.path());
  {
    ClipWriter w(dir.path(), sample_meta());
    test::write_text(w.add("gaze", "gaze.csv", 60, 30), "x");
    test::write_text(w.dir() / "depth.mkv", "x");
    CHECK(store.clip_ids("synth", "train").empty());  // not visible before commit
    w.commit();
  }
  {
    ClipMeta m = sample_meta();
    m.clip_id = "abandoned";
    ClipWriter w(dir.path(), m);
    test::write_text(w.dir() / "gaze.csv", "x");
    // destroyed without commit: nothing appears
  }
  {
    ClipMeta m = sample_meta();
    m.clip_id = "incomplete";
    ClipWriter w(dir.path(), m);
    CHECK_THROWS_WITH(w.commit(), Contains("did not write"));
  }
  CHECK(store.datasets() == std::vector<std::string>{"synth"});
  CHECK(store.splits("synth") == std::vector<std::string>{"train"});
  CHECK(store.clip_ids("synth", "train") == std::vector<std::string>{"rec0001_000003"});
  CHECK(store.contains("synth", "train", "rec0001_000003"));
  const Clip clip = store.open("synth", "train", "rec0001_000003");
  CHECK(clip.has("gaze"));
  CHECK_FALSE(clip.has("rgb"));
  CHECK_THROWS_WITH(clip.file("rgb"), Contains("no 'rgb'") && Contains("depth, gaze"));
  fs::remove(clip.dir() / "gaze.csv");
  CHECK_THROWS_WITH(Clip::open(clip.dir()), Contains("gaze.csv") && Contains("missing"));
  CHECK_THROWS_AS(ClipWriter(dir.path(),
                             [] {
                               auto m = sample_meta();
                               m.clip_id = "../x";
                               return m;
                             }()),
                  DataError);
}

TEST_CASE("stream CSVs round-trip exactly and reject malformed files", "[unit][clip]") {
  test::TempDir dir;
  StreamTable table;
  table.columns = {"x", "y"};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 60; ++k) {
    table.t.push_back(k / 30.0);
    table.rows.push_back({std::sin(k * 0.1), k == 7 ? nan : 1.0 / (k + 3)});
    table.valid.push_back(k != 7);
  }
  table.rows[3][0] = decimal_of_float(0.1f);
  write_stream_csv(dir / "gaze.csv", table);
  const StreamTable back = read_stream_csv(dir / "gaze.csv", {"x", "y"}, true, 60);
  for (int k = 0; k < 60; ++k) {
    CHECK(back.t[k] == table.t[k]);
    CHECK(back.valid[k] == table.valid[k]);
    CHECK(back.rows[k][0] == table.rows[k][0]);
    if (k != 7) CHECK(back.rows[k][1] == table.rows[k][1]);
  }
  CHECK(std::isnan(back.rows[7][1]));
  CHECK(test::read_text(dir / "gaze.csv").find("\n0.1,0.1,0.16666666666666666,1\n") != std::string::npos);
  CHECK(static_cast<float>(back.rows[3][0]) == 0.1f);

  SECTION("missing column") {
    test::write_text(dir / "g.csv", "t,x,valid\n0,0.5,1\n");
    CHECK_THROWS_WITH(read_stream_csv(dir / "g.csv", {"x", "y"}, true, 0),
                      Contains("g.csv:1") && Contains("expected 't,x,y,valid'"));
  }
  SECTION("non-monotonic timestamps") {
    test::write_text(dir / "g.csv", "t,x,y,valid\n0,0.5,0.5,1\n0.1,0.5,0.5,1\n0.05,0.5,0.5,1\n");
    CHECK_THROWS_WITH(read_stream_csv(dir / "g.csv", {"x", "y"}, true, 0),
                      Contains("g.csv:4") && Contains("does not increase"));
  }
  SECTION("NaN in a valid row") {
    test::write_text(dir / "g.csv", "t,x,y,valid\n0,nan,0.5,1\n");
    CHECK_THROWS_WITH(read_stream_csv(dir / "g.csv", {"x", "y"}, true, 0), Contains("g.csv:2") && Contains("'x'"));
  }
  SECTION("wrong row count") {
    CHECK_THROWS_WITH(read_stream_csv(dir / "gaze.csv", {"x", "y"}, true, 61), Contains("60 rows, expected 61"));
  }
}
