#pragma once
// Saving and loading a torch module's weights: written to a temporary name and renamed, and
// read back with every parameter and buffer checked against the module's own names and shapes
// (LibTorch's Module::load replaces tensors whatever their shape, so a file of another config
// would otherwise fail later, far from its cause).

#include <cstdint>
#include <string>

namespace torch::nn {
class Module;
}

namespace egom2p {

/// Atomic: `path` is complete or untouched.
void save_module(const torch::nn::Module& module, const std::string& path);

/// Number of trainable parameters (elements).
int64_t count_parameters(const torch::nn::Module& module);

/// DataError naming `path` and the first tensor that is missing or of another shape.
void load_module(torch::nn::Module& module, const std::string& path);

}  // namespace egom2p
