#include "framework/config/config.h"
#include "framework/config/config_node.h"
#include "framework/config/config_reader.h"
#include "framework/config/config_writer.h"
#include "tests/test_support.h"

using namespace egom2p;
using egom2p::test::TempDir;
using egom2p::test::write_text;

namespace {

struct Inner {
  int64_t n = 3;
  std::vector<double> weights{1.0};
  void visit(ConfigVisitor& v) {
    v.key("n", n, "a count").at_least(1);
    v.key("weights", weights, "per item").non_empty().positive();
  }
};

struct Toy {
  int64_t count = 1;
  double lr = 1e-4;
  bool flag = false;
  std::string mode = "fast";
  std::vector<std::string> names;
  std::vector<int64_t> levels{8, 5};
  Inner inner;
  void visit(ConfigVisitor& v) {
    v.key("count", count, "how many").at_least(0);
    v.key("lr", lr, "learning rate").positive();
    v.key("flag", flag, "a switch");
    v.key("mode", mode, "speed").one_of({"fast", "slow"});
    v.key("names", names, "labels");
    v.key("levels", levels, "levels").at_least(2);
    v.section("inner", inner);
  }
};

struct NeedsPath {
  std::string path;
  void visit(ConfigVisitor& v) { v.key("path", path, "input").required(); }
};

Toy read_toy(const std::string& text) {
  Toy toy;
  ConfigReader::read(parse_config_text(text, "toy.yaml"), toy);
  return toy;
}

// The message of the ConfigError that `f` throws ("" when it throws none).
template <class F>
std::string config_error(F f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("ConfigReader: reads every type and keeps defaults", "[framework][config]") {
  const Toy toy = read_toy(
      "count: 50M\nlr: 2.5e-5\nflag: yes\nmode: slow\nnames: [a, b]\nlevels: [8, 8, 5]\n"
      "inner:\n  weights: [0.5, 2]\n");
  CHECK(toy.count == 50000000);
  CHECK(toy.lr == Approx(2.5e-5));
  CHECK(toy.flag);
  CHECK(toy.mode == "slow");
  CHECK(toy.names == std::vector<std::string>{"a", "b"});
  CHECK(toy.levels == std::vector<int64_t>{8, 8, 5});
  CHECK(toy.inner.n == 3);  // default kept
  CHECK(toy.inner.weights == std::vector<double>{0.5, 2.0});
}

TEST_CASE("ConfigReader: errors name file, line, column and key", "[framework][config]") {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"count: 1\ncuont: 2\n", "toy.yaml:2:1: cuont: unknown key; did you mean 'count'?"},
      {"inner:\n  zzz: 2\n", "toy.yaml:2:3: inner.zzz: unknown key; known keys of inner: n, weights"},
      {"count: many\n", "toy.yaml:1:8: count: expected an integer (e.g. 8, 50M, 1.5B), got 'many'"},
      {"count: 1.5\n", "toy.yaml:1:8: count: expected an integer"},
      {"count: 12X\n", "toy.yaml:1:8: count: expected an integer"},
      {"count: -1\n", "toy.yaml:1:8: count: must be >= 0, got -1"},
      {"lr: 0\n", "toy.yaml:1:5: lr: must be > 0, got 0"},
      {"flag: maybe\n", "toy.yaml:1:7: flag: expected true or false, got 'maybe'"},
      {"mode: fats\n", "toy.yaml:1:7: mode: must be one of fast, slow, got 'fats'; did you mean 'fast'?"},
      {"names: a\n", "toy.yaml:1:8: names: expected a list"},
      {"levels: [8, 1]\n", "toy.yaml:1:9: levels: must be >= 2, got 1 (item 1)"},
      {"inner: 3\n", "toy.yaml:1:8: inner: expected a section (a map of keys), got '3'"},
      {"inner:\n  weights: []\n", "toy.yaml:2:12: inner.weights: must not be empty"},
      {"count: [1\n", "toy.yaml:2:1: <root>: invalid YAML"},
      {"count: 1\ncount: 2\n", "toy.yaml:2:1: count: duplicate key"},
  };
  for (const auto& c : cases) {
    INFO(c.text);
    const std::string what = config_error([&] { read_toy(c.text); });
    CHECK_THAT(what, Catch::StartsWith(c.expected));
  }
}

TEST_CASE("ConfigReader: a required key must be written", "[framework][config]") {
  NeedsPath n;
  const std::string what = config_error([&] { ConfigReader::read(parse_config_text("{}", "n.yaml"), n); });
  CHECK_THAT(what, Catch::Contains("path: missing required key"));
  ConfigReader::read(parse_config_text("path: a.mp4", "n.yaml"), n);
  CHECK(n.path == "a.mp4");
}

TEST_CASE("ConfigWriter: the dump reads back to the same values", "[framework][config]") {
  Toy toy = read_toy("count: 7\nlr: 3e-4\nnames: [x]\ninner:\n  n: 9\n  weights: [1, 2.5]\n");
  const std::string yaml = ConfigWriter::write(toy);
  CHECK_THAT(yaml, Catch::Contains("# learning rate"));
  const Toy again = read_toy(yaml);
  CHECK(again.count == 7);
  CHECK(again.lr == Approx(3e-4));
  CHECK(again.names == toy.names);
  CHECK(again.inner.n == 9);
  CHECK(again.inner.weights == toy.inner.weights);
  CHECK(again.mode == toy.mode);
}

TEST_CASE("ConfigWriter::changed_keys: the keys that differ from a reference, docs ignored", "[framework][config]") {
  Toy defaults;
  const std::string reference = ConfigWriter::write(defaults);
  CHECK(ConfigWriter::changed_keys(reference, reference).empty());
  Toy toy = read_toy("lr: 3e-4\ninner:\n  weights: [1, 2.5]\n");
  CHECK(ConfigWriter::changed_keys(ConfigWriter::write(toy), reference) == "inner.weights: [1.0, 2.5]\nlr: 0.0003\n");
  // A doc edit changes the dump's text, not the keys; a key the reference lacks is listed.
  std::string edited = reference;
  edited.replace(edited.find("# learning rate"), 15, "# the step size");
  CHECK(ConfigWriter::changed_keys(edited, reference).empty());
  CHECK(ConfigWriter::changed_keys(reference + "extra: 1\n", reference) == "extra: 1\n");
  CHECK(ConfigWriter::changed_keys(reference, reference + "extra: 1\n") == "extra: (absent)\n");
}

TEST_CASE("load_config_file: base layering merges maps and replaces scalars", "[framework][config]") {
  TempDir dir;
  write_text(dir / "common/base.yaml", "count: 1\nlr: 0.1\ninner:\n  n: 4\n  weights: [3]\n");
  write_text(dir / "run.yaml", "base: common/base.yaml\ncount: 2\ninner:\n  n: 5\n");
  Toy toy;
  ConfigReader::read(load_config_file((dir / "run.yaml").string()), toy);
  CHECK(toy.count == 2);
  CHECK(toy.lr == Approx(0.1));
  CHECK(toy.inner.n == 5);
  CHECK(toy.inner.weights == std::vector<double>{3.0});

  // An error in the base file points into the base file.
  write_text(dir / "common/base.yaml", "count: 1\nlr: -1\n");
  const std::string what = config_error([&] {
    Toy t;
    ConfigReader::read(load_config_file((dir / "run.yaml").string()), t);
  });
  CHECK_THAT(what, Catch::Contains("common/base.yaml:2:5: lr: must be > 0"));
}

TEST_CASE("load_config_file: cycles and missing bases are errors at the base key", "[framework][config]") {
  TempDir dir;
  write_text(dir / "a.yaml", "base: b.yaml\n");
  write_text(dir / "b.yaml", "count: 1\nbase: [a.yaml]\n");
  CHECK_THAT(config_error([&] { load_config_file((dir / "a.yaml").string()); }),
             Catch::Contains("b.yaml:2:8: base: include cycle: ") && Catch::Contains("a.yaml"));
  write_text(dir / "c.yaml", "base: nope.yaml\n");
  CHECK_THAT(config_error([&] { load_config_file((dir / "c.yaml").string()); }),
             Catch::Contains("c.yaml:1:7: base: config file") && Catch::Contains("does not exist"));
  CHECK_THAT(config_error([&] { load_config_file((dir / "missing.yaml").string()); }),
             Catch::Contains("missing.yaml") && Catch::Contains("does not exist"));
}

TEST_CASE("apply_config_override: sets nested keys and rejects bad paths", "[framework][config]") {
  ConfigNode root = parse_config_text("count: 1\ninner:\n  n: 2\n", "toy.yaml");
  apply_config_override(root, "inner.n=8");
  apply_config_override(root, "names=[p, q]");
  apply_config_override(root, "lr=1e-3");
  Toy toy;
  ConfigReader::read(root, toy);
  CHECK(toy.inner.n == 8);
  CHECK(toy.names == std::vector<std::string>{"p", "q"});
  CHECK(toy.lr == Approx(1e-3));

  CHECK_THAT(config_error([&] { apply_config_override(root, "count"); }),
             Catch::Contains("--set count: count: expected key=value"));
  CHECK_THAT(config_error([&] { apply_config_override(root, "inner..n=1"); }), Catch::Contains("empty key segment"));
  CHECK_THAT(config_error([&] { apply_config_override(root, "count.x=1"); }),
             Catch::Contains("--set count.x=1: count: is '1' (set at toy.yaml:1:8), not a section"));
  ConfigNode typo = root;
  apply_config_override(typo, "inner.nn=3");
  CHECK_THAT(config_error([&] {
               Toy t;
               ConfigReader::read(typo, t);
             }),
             Catch::StartsWith("--set inner.nn=3: inner.nn: unknown key; did you mean 'n'?"));
}

TEST_CASE("Config: shared keys, profile defaults and modality sections", "[framework][config]") {
  TempDir dir;
  write_text(dir / "run.yaml", "seed: 5\nprofile: base\nruntime:\n  threads: 2\n");
  Config c = load_config((dir / "run.yaml").string(), {"out=runs/x"});
  CHECK(c.seed == 5);
  CHECK(c.out == "runs/x");
  CHECK(c.profile == "base");
  CHECK(c.runtime.threads == 2);
  CHECK(c.runtime.device == "cpu");
  const std::string dump = c.dump();
  CHECK_THAT(dump, Catch::Contains("seed: 5") && Catch::Contains("threads: 2"));

  write_text(dir / "bad.yaml", "runtime:\n  device: gpu0\n");
  CHECK_THAT(config_error([&] { load_config((dir / "bad.yaml").string()); }),
             Catch::Contains("bad.yaml:2:11: runtime.device: 'gpu0' is not a device"));
  write_text(dir / "bad2.yaml", "profile: large\n");
  CHECK_THAT(config_error([&] { load_config((dir / "bad2.yaml").string()); }),
             Catch::Contains("bad2.yaml:1:10: profile: must be one of tiny, base"));
}
