#pragma once
// A TorchScript archive (what torch.jit.save writes, e.g. Cosmos' encoder.jit) read as data: the
// pickled module tree of `data.pkl` walked for its tensors (parameters and buffers under their
// dotted names, as named_parameters / named_buffers give them) and module classes. The archive's
// code (`code/`), debug records and constants are never run or parsed, so an archive written by
// a newer PyTorch than this LibTorch reads as well as one of its own.

#include <ATen/core/Tensor.h>

#include <string>
#include <utility>
#include <vector>

namespace egom2p {

struct ScriptArchive {
  std::string path;
  std::string version;  // the `version` record (the archive's file-format version), "" if absent
  /// Module path -> class ("" the root: "__torch__.torch.nn.modules.container.Sequential"), with
  /// TorchScript's name mangling ("___torch_mangle_<n>.") removed.
  std::vector<std::pair<std::string, std::string>> modules;
  /// "encoder.conv_in.0.conv3d.weight" -> tensor, in the file's order.
  std::vector<std::pair<std::string, at::Tensor>> tensors;

  /// The tensor of that name, or null.
  const at::Tensor* find(const std::string& name) const;
  /// The class of the module at that path ("" if none).
  std::string module_class(const std::string& module_path) const;
};

/// DataError naming the file when it is not a TorchScript archive (a torch.save checkpoint, a
/// truncated file, a root that is not a scripted module).
ScriptArchive read_script_archive(const std::string& path);

}  // namespace egom2p
