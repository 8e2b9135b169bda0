#include "framework/plugins/registry.h"

#include "tests/test_support.h"  // c10 logging before Catch: Catch keeps CHECK in a unity batch

using namespace egom2p;

namespace {

// Registrations pass the address of a static object: dladdr names the shared object holding it.
const int kAnchor = 0;

struct Widget {
  static constexpr const char* kRegistryName = "widget";
  virtual ~Widget() = default;
  virtual int size() const = 0;
};
struct Small : Widget {
  int size() const override { return 1; }
};
struct Sized : Widget {
  explicit Sized(int n) : n(n) {}
  int size() const override { return n; }
  int n;
};

}  // namespace

TEST_CASE("Registry: creates by name and lists names sorted", "[framework][registry]") {
  Registry<Widget> r;
  r.add(
      "small", "one", [] { return std::make_unique<Small>(); }, &kAnchor);
  r.add(
      "alpha", "two", [] { return std::make_unique<Small>(); }, &kAnchor);
  CHECK(r.create("small")->size() == 1);
  CHECK(r.names() == std::vector<std::string>{"alpha", "small"});
  CHECK(r.contains("alpha"));
  CHECK_FALSE(r.contains("beta"));
  CHECK_NOTHROW(r.check());
  // The origin is the shared object holding the anchor: this test executable.
  CHECK_THAT(r.at("small").origin, Catch::Contains("test_framework"));
}

TEST_CASE("Registry: factories with arguments", "[framework][registry]") {
  Registry<Widget, int> r;
  r.add(
      "sized", "", [](int n) { return std::make_unique<Sized>(n); }, &kAnchor);
  CHECK(r.create("sized", 7)->size() == 7);
}

TEST_CASE("Registry: an unknown name lists the registered ones", "[framework][registry]") {
  Registry<Widget> r;
  r.add(
      "gaze", "", [] { return std::make_unique<Small>(); }, &kAnchor);
  r.add(
      "cam", "", [] { return std::make_unique<Small>(); }, &kAnchor);
  try {
    r.create("gzae");
    FAIL("no error");
  } catch (const UsageError& e) {
    CHECK(std::string(e.what()) == "unknown widget 'gzae'; did you mean 'gaze'?; registered: cam, gaze");
  }
}

TEST_CASE("Registry: duplicates and bad names are reported by check()", "[framework][registry]") {
  Registry<Widget> r;
  r.add(
      "small", "", [] { return std::make_unique<Small>(); }, &kAnchor);
  r.add(
      "small", "", [] { return std::make_unique<Small>(); }, &kAnchor);  // never throws here
  r.add(
      "Bad-Name", "", [] { return std::make_unique<Small>(); }, &kAnchor);
  CHECK(r.names() == std::vector<std::string>{"small"});
  try {
    r.check();
    FAIL("no error");
  } catch (const Error& e) {
    CHECK_THAT(e.what(), Catch::Contains("widget 'small' registered twice"));
    CHECK_THAT(e.what(), Catch::Contains("'Bad-Name'") && Catch::Contains("[a-z0-9_]+"));
  }
  CHECK(is_valid_registry_name("imu_6axis"));
  CHECK_FALSE(is_valid_registry_name(""));
  CHECK_FALSE(is_valid_registry_name("Rgb"));
}
