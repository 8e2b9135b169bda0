#pragma once
// Loading user-supplied TorchScript networks (tokenizers, FVD / LPIPS feature networks) with an
// error that names the file and the likely cause instead of a c10 backtrace.

#include <torch/csrc/jit/api/module.h>

#include <string>

namespace egom2p::models {

/// torch::jit::load in eval mode; `role` says what the file was meant to be ("FVD network").
/// UsageError for an empty path, IoError for a missing file, DataError for an unreadable one.
torch::jit::Module load_torchscript(const std::string& path, const std::string& role);

}  // namespace egom2p::models
