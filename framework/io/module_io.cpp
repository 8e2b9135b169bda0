#include "framework/io/module_io.h"

#include "framework/runtime/error.h"

#include <fmt/ranges.h>
#include <torch/nn/module.h>
#include <torch/serialize.h>

#include <filesystem>
#include <map>

namespace egom2p {
namespace {

std::map<std::string, at::Tensor> named_tensors(const torch::nn::Module& m) {
  std::map<std::string, at::Tensor> out;
  for (const auto& p : m.named_parameters()) out[p.key()] = p.value();
  for (const auto& b : m.named_buffers()) out[b.key()] = b.value();
  return out;
}

}  // namespace

int64_t count_parameters(const torch::nn::Module& module) {
  int64_t n = 0;
  for (const auto& p : module.parameters()) n += p.numel();
  return n;
}

void save_module(const torch::nn::Module& module, const std::string& path) {
  torch::serialize::OutputArchive archive;
  module.save(archive);
  const std::string tmp = path + ".tmp";
  archive.save_to(tmp);
  std::filesystem::rename(tmp, path);
}

void load_module(torch::nn::Module& module, const std::string& path) {
  EGOM2P_CHECK(std::filesystem::is_regular_file(path), IoError, "{}: no such weights file", path);
  std::map<std::string, std::vector<int64_t>> expected;
  for (const auto& [name, t] : named_tensors(module)) expected[name] = t.sizes().vec();
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    module.load(archive);
  } catch (const c10::Error& e) {
    throw DataError(fmt::format("{}: not weights of this model / config: {}", path, e.what_without_backtrace()));
  }
  for (const auto& [name, t] : named_tensors(module)) {
    const auto& want = expected.at(name);
    EGOM2P_CHECK(t.sizes().vec() == want, DataError,
                 "{}: not weights of this model / config: '{}' is [{}] in the file, [{}] here", path, name,
                 fmt::join(t.sizes(), ", "), fmt::join(want, ", "));
  }
}

}  // namespace egom2p
