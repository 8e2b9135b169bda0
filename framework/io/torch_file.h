#pragma once
// PyTorch's zip file format without Python: what torch.save writes (a checkpoint:
// `<name>/data.pkl`,
// `<name>/data/<key>` storages, `version`, `byteorder`) and the tensor part of TorchScript archives
// (`constants.pkl`, the module tree's `data.pkl`). Tensors are rebuilt from their storages
// (torch._utils._rebuild_tensor_v2, _rebuild_parameter; float32 / float64 / bfloat16 / float16 /
// int64 / int32 / int16 / int8 / uint8 / bool, shared storages with offsets and strides); every
// other class stays an inert object (framework/io/pickle.h). Nothing in the file is executed.

#include <string>
#include <vector>

#include "framework/io/pickle.h"

namespace egom2p {

/// The pickle `pickle_name` ("data.pkl", "constants.pkl") of a torch zip archive, with its
/// tensors. DataError naming the file (and entry) on anything malformed: a truncated archive, a
/// storage shorter than its tensor, an unknown opcode, a big-endian file.
PickleValue read_torch_pickle(const std::string& path, const std::string& pickle_name = "data.pkl");

/// The names of the archive's entries below its top folder ("data.pkl", "code/__torch__.py", ...).
std::vector<std::string> torch_archive_records(const std::string& path);

/// The bytes of one record below the archive's top folder ("version"), "" when it has none.
std::string read_torch_record(const std::string& path, const std::string& record);

/// Writes `root` as torch.save does (protocol 2, storages as `archive/data/<n>`, tensors sharing a
/// storage share it in the file), atomically. Python's torch.load reads it back.
void write_torch_file(const std::string& path, const PickleValue& root);

/// argparse.Namespace with these fields, as the official training scripts keep their arguments.
PickleValue make_namespace(const std::vector<std::pair<std::string, PickleValue>>& fields);

/// collections.OrderedDict of name -> tensor, in this order (a state_dict).
PickleValue make_state_dict(const std::vector<std::pair<std::string, at::Tensor>>& tensors);

}  // namespace egom2p
