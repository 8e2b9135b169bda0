#include "framework/io/torchscript_archive.h"

#include "framework/io/torch_file.h"
#include "framework/runtime/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

namespace egom2p {
namespace {

bool is_script_module(const PickleValue& v) {
  return v.is(PickleValue::Kind::kObject) && v.class_name().rfind("__torch__.", 0) == 0 &&
         v.object_state().is(PickleValue::Kind::kDict);
}

// "__torch__.m.___torch_mangle_873.Conv3d" -> "__torch__.m.Conv3d": TorchScript renames classes it
// compiles twice.
std::string demangled(std::string name) {
  static const std::string kMangle = "___torch_mangle_";
  for (size_t at = name.find(kMangle); at != std::string::npos; at = name.find(kMangle, at)) {
    size_t end = at + kMangle.size();
    while (end < name.size() && std::isdigit(static_cast<unsigned char>(name[end]))) ++end;
    name.erase(at, end + 1 - at);  // and the dot after it
  }
  return name;
}

void collect(const PickleValue& module, const std::string& prefix, ScriptArchive& out) {
  out.modules.emplace_back(prefix, demangled(module.class_name()));
  for (const auto& [key, value] : module.object_state().entries()) {
    if (!key.is(PickleValue::Kind::kString)) continue;
    const std::string name = prefix.empty() ? key.as_string() : prefix + "." + key.as_string();
    if (value.is(PickleValue::Kind::kTensor))
      out.tensors.emplace_back(name, value.as_tensor());
    else if (is_script_module(value))
      collect(value, name, out);
  }
}

}  // namespace

const at::Tensor* ScriptArchive::find(const std::string& name) const {
  const auto it = std::find_if(tensors.begin(), tensors.end(), [&](const auto& t) { return t.first == name; });
  return it == tensors.end() ? nullptr : &it->second;
}

std::string ScriptArchive::module_class(const std::string& module_path) const {
  for (const auto& [p, c] : modules)
    if (p == module_path) return c;
  return "";
}

ScriptArchive read_script_archive(const std::string& path) {
  ScriptArchive out;
  out.path = path;
  const std::vector<std::string> records = torch_archive_records(path);
  const auto has = [&](const std::string& r) { return std::find(records.begin(), records.end(), r) != records.end(); };
  EGOM2P_CHECK(
      has("data.pkl") && (has("constants.pkl") || std::any_of(records.begin(), records.end(),
                                                              [](const auto& r) { return r.rfind("code/", 0) == 0; })),
      DataError, "{}: not a TorchScript archive (torch.jit.save writes data.pkl, constants.pkl and code/)", path);
  const PickleValue root = read_torch_pickle(path, "data.pkl");
  EGOM2P_CHECK(is_script_module(root), DataError, "{}: the archive's data.pkl holds {}, not a scripted module", path,
               root.describe());
  collect(root, "", out);
  out.version = read_torch_record(path, "version");
  if (out.version.size() >= 64) out.version.clear();  // not a version number
  while (!out.version.empty() && std::isspace(static_cast<unsigned char>(out.version.back()))) out.version.pop_back();
  return out;
}

}  // namespace egom2p
