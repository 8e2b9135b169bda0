// `egom2p import egom2p` and `egom2p export --format official` on the official-code fixtures.
#include <filesystem>

#include "tests/test_support.h"

namespace {
using namespace egom2p::test;
namespace fs = std::filesystem;

std::string fixture(const std::string& name) {
  return std::string(EGOM2P_SOURCE_DIR) + "/tests/fixtures/official/" + name;
}

bool same_bytes(const fs::path& a, const fs::path& b) { return read_text(a) == read_text(b) && !read_text(a).empty(); }

}  // namespace

TEST_CASE("An official checkpoint imports, exports as the official layout, and imports back unchanged", "[official]") {
  TempDir tmp;
  const auto imported =
      egom2p_cli("import egom2p --checkpoint " + fixture("egom2p_swiglu.pth") + " --out " + (tmp / "run").string());
  REQUIRE(imported.exit_code == 0);
  CHECK(imported.output.find("egom2p_fixture_2e_2d_swiglu_nobias") != std::string::npos);
  CHECK(imported.output.find("rgb (5x32x32 x 320)") != std::string::npos);
  for (const char* f : {"config.yaml", "model.pt", "tokens/manifest.yaml", "official_args.yaml"})
    CHECK(fs::exists(tmp / "run" / f));
  const auto exported =
      egom2p_cli("export --run " + (tmp / "run").string() + " --out " + (tmp / "exported.pth").string());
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
  const auto no_file =
      egom2p_cli("import egom2p --checkpoint " + (tmp / "none.pth").string() + " --out " + (tmp / "run").string());
  CHECK(no_file.exit_code == 1);
  CHECK(no_file.output.find("none.pth: no such checkpoint") != std::string::npos);
  const auto no_run = egom2p_cli("export --run " + (tmp / "nothing").string() + " --out " + (tmp / "x.pth").string());
  CHECK(no_run.exit_code == 1);
  CHECK(no_run.output.find("not a pretraining run folder") != std::string::npos);
  const auto bad_format = egom2p_cli("export --run x --format onnx --out x.pth");
  CHECK(bad_format.exit_code == 2);
}

TEST_CASE("predict takes official token files, writes tokens.npz and the first step's logits", "[official]") {
  TempDir tmp;
  REQUIRE(egom2p_cli("import egom2p --checkpoint " + fixture("egom2p_swiglu.pth") + " --out " + (tmp / "run").string())
              .exit_code == 0);
  const std::string predict = "predict --checkpoint " + (tmp / "run").string() + " --target cam --steps 3 --fp32 ";
  SECTION("the official decode's tokens and logits") {
    const auto r =
        egom2p_cli(predict + "--sampling official --save-logits --input-tokens rgb=" + fixture("rgb_tokens.npz") +
                   " --out " + (tmp / "p").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("tokens only: the run has no cam tokenizer") != std::string::npos);
    // Compared in PyTorch's numpy with the official generate()'s tokens and forward's logits.
    const auto check = run_command(
        "/usr/bin/python3 -c \"import numpy as n; d = n.load('" + fixture("egom2p_outputs.npz") + "'); t = n.load('" +
        (tmp / "p" / "tokens.npz").string() + "')['arr_0']; l = n.load('" + (tmp / "p" / "logits.npy").string() +
        "'); p = n.load('" + (tmp / "p" / "logits_positions.npy").string() +
        "'); assert t.dtype == n.int64 and (t == d['rgb2cam_decoded']).all(); assert (p == "
        "d['rgb2cam_positions']).all();"
        " print('max', abs(l - d['rgb2cam_logits']).max())\"");
    INFO(check.output);
    REQUIRE(check.exit_code == 0);
    CHECK(std::stod(check.output.substr(check.output.find("max") + 4)) < 1e-4);
  }
  SECTION("a token file of ids outside the vocabulary, or of another size, is refused with its name") {
    const auto big = egom2p_cli(predict + "--input-tokens rgb=" + realdata("egom2p_examples/rgb2cam_egoexo.npz"));
    CHECK(big.exit_code == 1);
    CHECK(big.output.find("rgb2cam_egoexo.npz: id 8830 at position 0 is outside the rgb vocabulary (0 to 319)") !=
          std::string::npos);
    const auto shape = egom2p_cli(predict + "--input-tokens gaze=" + fixture("rgb_tokens.npz"));
    CHECK(shape.exit_code == 1);
    CHECK(shape.output.find("5120 ids of shape [5, 32, 32], gaze has 30 token positions") != std::string::npos);
    const auto syntax = egom2p_cli(predict + "--input-tokens " + fixture("rgb_tokens.npz"));
    CHECK(syntax.exit_code == 2);
    const auto none = egom2p_cli(predict);
    CHECK(none.exit_code == 2);
    CHECK(none.output.find("nothing to condition on") != std::string::npos);
  }
}

TEST_CASE(
    "The official camera and gaze tokenizers: import, the official files both ways, export, and "
    "decoding a run's predictions",
    "[official]") {
  TempDir tmp;
  const std::string vq = fixture("vqvae_outputs.npz");
  for (const std::string m : {"cam", "gaze"}) {
    const std::string dir = (tmp / m).string();
    REQUIRE(
        egom2p_cli("import vqvae --modality " + m + " --checkpoint " + fixture("vqvae_" + m + ".pth") + " --out " + dir)
            .exit_code == 0);
    const std::string input = realdata("egom2p_examples/" + m + ".npy");
    if (input.empty()) continue;
    const std::string extra = m == "gaze" ? " --pixels 896x504 --crop 480x480" : "";
    const auto enc = egom2p_cli("tokenizer encode --tokenizer " + dir + " --input " + input + extra + " --out " +
                                (tmp / (m + "-tok.npz")).string());
    INFO(enc.output);
    REQUIRE(enc.exit_code == 0);
    REQUIRE(egom2p_cli("tokenizer decode --tokenizer " + dir + " --input " + (tmp / (m + "-tok.npz")).string() +
                       " --out " + (tmp / (m + "-recon.npy")).string())
                .exit_code == 0);
    const auto check = run_command("/usr/bin/python3 -c \"import numpy as n; d = n.load('" + vq + "'); t = n.load('" +
                                   (tmp / (m + "-tok.npz")).string() + "')['arr_0']; r = n.load('" +
                                   (tmp / (m + "-recon.npy")).string() + "'); assert (t == d['" + m +
                                   "_tokens']).all(), t; print('max', abs(r - d['" + m + "_recon']).max())\"");
    INFO(check.output);
    REQUIRE(check.exit_code == 0);
    CHECK(std::stod(check.output.substr(check.output.find("max") + 4)) < 1e-5);
    REQUIRE(egom2p_cli("export --tokenizer " + dir + " --out " + (tmp / (m + ".pth")).string()).exit_code == 0);
    const auto loads = run_command("/usr/bin/python3 " + fixture("check_export_loads.py") + " " +
                                   (tmp / (m + ".pth")).string() + " " + fixture("vqvae_" + m + ".pth"));
    INFO(loads.output);
    CHECK(loads.exit_code == 0);
  }
  SECTION("an imported model decodes its predictions with them") {
    REQUIRE(egom2p_cli("import egom2p --checkpoint " + fixture("egom2p_swiglu.pth") + " --out " +
                       (tmp / "run").string() + " --tokenizer cam=" + (tmp / "cam").string())
                .exit_code == 0);
    const auto r = egom2p_cli("predict --checkpoint " + (tmp / "run").string() + " --target cam --steps 3 --fp32 " +
                              "--input-tokens rgb=" + fixture("rgb_tokens.npz") + " --out " + (tmp / "p").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    for (const char* f : {"tokens.npz", "cam.npy", "cam_tum.txt"}) CHECK(fs::exists(tmp / "p" / f));
  }
  SECTION("a tokenizer of the other modality, or of another codebook, is refused") {
    const auto other = egom2p_cli("import vqvae --modality gaze --checkpoint " + fixture("vqvae_cam.pth") + " --out " +
                                  (tmp / "x").string());
    CHECK(other.exit_code == 1);
    CHECK(other.output.find("a cam tokenizer, not a gaze one") != std::string::npos);
    const auto link = egom2p_cli("import egom2p --checkpoint " + fixture("egom2p_swiglu.pth") + " --out " +
                                 (tmp / "run2").string() + " --tokenizer gaze=" + (tmp / "cam").string());
    CHECK(link.exit_code == 1);
    CHECK(link.output.find("a cam tokenizer") != std::string::npos);
    const auto bad_pixels = egom2p_cli("tokenizer encode --tokenizer " + (tmp / "gaze").string() +
                                       " --input x.npy --out y.npz --pixels 896by504");
    CHECK(bad_pixels.exit_code == 2);
  }
}

TEST_CASE("tokenizer encode and export refuse bad signal files and arguments with what is wrong", "[official]") {
  TempDir tmp;
  const std::string cam = (tmp / "cam").string();
  REQUIRE(
      egom2p_cli("import vqvae --modality cam --checkpoint " + fixture("vqvae_cam.pth") + " --out " + cam).exit_code ==
      0);
  const auto made = run_command("/usr/bin/python3 -c \"import numpy as n; n.save('" + (tmp / "short.npy").string() +
                                "', n.zeros((59, 9))); p = n.tile(n.eye(4), (60, 1, 1)); p[3, 0, 0] = n.nan; n.save('" +
                                (tmp / "nan.npy").string() + "', p)\"");
  REQUIRE(made.exit_code == 0);
  auto encode = [&](const std::string& input) {
    return egom2p_cli("tokenizer encode --tokenizer " + cam + " --input " + input + " --out " +
                      (tmp / "t.npz").string());
  };
  const auto shape = encode((tmp / "short.npy").string());
  CHECK(shape.exit_code == 1);
  CHECK(shape.output.find("short.npy: poses of shape [59, 9], expected [60, 4, 4] or [60, 9]") != std::string::npos);
  const auto nan = encode((tmp / "nan.npy").string());
  CHECK(nan.exit_code == 1);
  CHECK(nan.output.find("nan.npy: the poses hold NaN or infinite values") != std::string::npos);
  write_text(tmp / "poses.txt", "1 2 3\n");
  const auto text = encode((tmp / "poses.txt").string());
  CHECK(text.exit_code == 2);
  CHECK(text.output.find("cam footage is an .npy") != std::string::npos);
  const auto both = egom2p_cli("export --run " + cam + " --tokenizer " + cam + " --out x.pth");
  CHECK(both.exit_code == 2);
  CHECK(both.output.find("give one of --run, --tokenizer and --init-config") != std::string::npos);
}
