// `egom2p import egom2p` and `egom2p export --format official` on the official-code fixtures.
#include "tests/test_support.h"

#include <filesystem>

namespace {
using namespace egom2p::test;
namespace fs = std::filesystem;

std::string fixture(const std::string& name) { return std::string(EGOM2P_SOURCE_DIR) + "/tests/fixtures/official/" + name; }

bool same_bytes(const fs::path& a, const fs::path& b) { return read_text(a) == read_text(b) && !read_text(a).empty(); }

}  // namespace

TEST_CASE("An official checkpoint imports, exports as the official layout, and imports back unchanged", "[official]") {
  TempDir tmp;
  const auto imported = egom2p_cli("import egom2p --checkpoint " + fixture("egom2p_swiglu.pth") + " --out " +
                                   (tmp / "run").string());
  REQUIRE(imported.exit_code == 0);
  CHECK(imported.output.find("egom2p_fixture_2e_2d_swiglu_nobias") != std::string::npos);
  CHECK(imported.output.find("rgb (5x32x32 x 320)") != std::string::npos);
  for (const char* f : {"config.yaml", "model.pt", "tokens/manifest.yaml", "official_args.yaml"})
    CHECK(fs::exists(tmp / "run" / f));
  const auto exported = egom2p_cli("export --run " + (tmp / "run").string() + " --out " + (tmp / "exported.pth").string());
  REQUIRE(exported.exit_code == 0);
  SECTION("PyTorch loads it with the official keys, shapes, dtypes, values and ties") {
    const auto check = run_command("/usr/bin/python3 " + fixture("check_export_loads.py") + " " +
                                   (tmp / "exported.pth").string() + " " + fixture("egom2p_swiglu.pth"));
    INFO(check.output);
    CHECK(check.exit_code == 0);
    CHECK(check.output.find("export ok") != std::string::npos);
  }
  SECTION("import(export(x)) is x") {
    REQUIRE(egom2p_cli("import egom2p --checkpoint " + (tmp / "exported.pth").string() + " --out " +
                       (tmp / "again").string())
                .exit_code == 0);
    CHECK(same_bytes(tmp / "run" / "model.pt", tmp / "again" / "model.pt"));
  }
}

TEST_CASE("A checkpoint that does not fit the model names the keys, and nothing is written", "[official]") {
  TempDir tmp;
  const auto r = egom2p_cli("import egom2p --checkpoint " + fixture("egom2p_gelu.pth") + " --out " +
                            (tmp / "run").string() + " --set model.tie_heads=true");
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("unexpected keys: decoder_embeddings.tok_cam.to_logits.weight") != std::string::npos);
  CHECK_FALSE(fs::exists(tmp / "run"));
}

TEST_CASE("Import and export refuse what is not there", "[official]") {
  TempDir tmp;
  const auto no_file = egom2p_cli("import egom2p --checkpoint " + (tmp / "none.pth").string() + " --out " +
                                  (tmp / "run").string());
  CHECK(no_file.exit_code == 1);
  CHECK(no_file.output.find("none.pth: no such checkpoint") != std::string::npos);
  const auto no_run = egom2p_cli("export --run " + (tmp / "nothing").string() + " --out " + (tmp / "x.pth").string());
  CHECK(no_run.exit_code == 1);
  CHECK(no_run.output.find("not a pretraining run folder") != std::string::npos);
  const auto bad_format = egom2p_cli("export --run x --format onnx --out x.pth");
  CHECK(bad_format.exit_code == 2);
}
