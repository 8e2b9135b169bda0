// TorchScript archives read as data (framework/io/torchscript_archive.h): a traced module written by
// Debian's PyTorch 1.13 (tests/fixtures/cosmos/make_fixtures.py), the same module re-packed with
// the records a newer PyTorch writes, and the constants pickle.
#include "framework/io/torchscript_archive.h"

#include <ATen/ATen.h>

#include "framework/io/torch_file.h"
#include "framework/runtime/error.h"
#include "tests/newer_archive.h"
#include "tests/test_support.h"

namespace {
using namespace egom2p;
using egom2p::test::TempDir;

std::string cosmos_fixture(const std::string& name) {
  return std::string(EGOM2P_SOURCE_DIR) + "/tests/fixtures/cosmos/" + name;
}

// other.jit = torch.jit.trace(Sequential(Conv3d(3, 4, 3), GroupNorm(1, 4))).
void check_other(const ScriptArchive& a) {
  CHECK(a.module_class("") == "__torch__.torch.nn.modules.container.Sequential");
  CHECK(a.module_class("0") == "__torch__.torch.nn.modules.conv.Conv3d");
  CHECK(a.module_class("1") == "__torch__.torch.nn.modules.normalization.GroupNorm");
  REQUIRE(a.tensors.size() == 4);
  CHECK(a.tensors[0].first == "0.weight");
  CHECK(a.find("0.weight")->sizes() == at::IntArrayRef({4, 3, 3, 3, 3}));
  CHECK(a.find("0.bias")->sizes() == at::IntArrayRef({4}));
  CHECK(at::equal(*a.find("1.weight"), at::ones({4})));  // GroupNorm's initial affine
  CHECK(at::equal(*a.find("1.bias"), at::zeros({4})));
  // Conv3d's default init: uniform within 1 / sqrt(fan_in).
  CHECK(a.find("0.weight")->abs().max().item<double>() <= 1.0 / std::sqrt(81.0) + 1e-7);
  CHECK(a.find("missing") == nullptr);
}

}  // namespace

TEST_CASE("A traced module's tensors and classes, without running it", "[torchscript]") {
  const ScriptArchive a = read_script_archive(cosmos_fixture("other.jit"));
  CHECK_FALSE(a.version.empty());
  check_other(a);
}

TEST_CASE("An archive with a newer PyTorch's records and code reads the same", "[torchscript]") {
  TempDir tmp;
  const std::string path = test::repack_as_newer_torch(cosmos_fixture("other.jit"), (tmp / "newer.jit").string());
  const ScriptArchive a = read_script_archive(path);
  CHECK(a.version == "10");
  check_other(a);
  const ScriptArchive original = read_script_archive(cosmos_fixture("other.jit"));
  CHECK(at::equal(*a.find("0.weight"), *original.find("0.weight")));
}

TEST_CASE("The constants pickle's tensors come from constants/", "[torchscript]") {
  // The Cosmos encoder's traced constants include torch.tensor(2.0) of the Haar rescale.
  const PickleValue constants = read_torch_pickle(cosmos_fixture("dv4x8x8/encoder.jit"), "constants.pkl");
  REQUIRE(constants.is(PickleValue::Kind::kTuple));
  bool two = false;
  for (const PickleValue& c : constants.items())
    if (c.is(PickleValue::Kind::kTensor) && c.as_tensor().numel() == 1 && c.as_tensor().item<double>() == 2.0)
      two = true;
  CHECK(two);
}

TEST_CASE("A torch.save checkpoint or a broken archive is not a TorchScript module", "[torchscript]") {
  const std::string checkpoint = std::string(EGOM2P_SOURCE_DIR) + "/tests/fixtures/official/vqvae_cam.pth";
  CHECK_THROWS_WITH(read_script_archive(checkpoint), Catch::Contains("not a TorchScript archive"));
  TempDir tmp;
  const std::string text = test::read_text(cosmos_fixture("other.jit"));
  test::write_text(tmp / "cut.jit", text.substr(0, text.size() - 100));
  CHECK_THROWS_AS(read_script_archive((tmp / "cut.jit").string()), DataError);
}
