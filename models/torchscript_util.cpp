#include "models/torchscript_util.h"

#include "framework/runtime/error.h"

#include <torch/script.h>

#include <filesystem>

namespace egom2p::models {

torch::jit::Module load_torchscript(const std::string& path, const std::string& role) {
  EGOM2P_CHECK(!path.empty(), UsageError, "no {} file configured", role);
  EGOM2P_CHECK(std::filesystem::is_regular_file(path), IoError, "{}: no such TorchScript {} file", path, role);
  try {
    torch::jit::Module m = torch::jit::load(path);
    m.eval();
    return m;
  } catch (const c10::Error& e) {
    throw DataError(
        fmt::format("{}: cannot load as a TorchScript {} (an archive of a newer PyTorch, or "
                    "operators this LibTorch lacks?): {}",
                    path, role, e.what_without_backtrace()));
  }
}

}  // namespace egom2p::models
