#include "framework/plugins/registry.h"

#include <dlfcn.h>

#include <filesystem>

namespace egom2p {

std::string shared_object_of(const void* address) {
  Dl_info info{};
  if (dladdr(address, &info) == 0 || info.dli_fname == nullptr) return "?";
  std::error_code ec;
  const auto canonical = std::filesystem::weakly_canonical(info.dli_fname, ec);
  return ec ? std::string(info.dli_fname) : canonical.string();
}

bool is_valid_registry_name(const std::string& name) {
  if (name.empty()) return false;
  return std::all_of(name.begin(), name.end(),
                     [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
}

}  // namespace egom2p
