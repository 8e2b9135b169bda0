#pragma once
// NumPy's .npy and .npz files, read and written without Python: the official EgoM2P token files
// (`arr_0` of an .npz) and signal arrays. Little-endian bool / uint8 / int8 / int16 / uint16 /
// int32 / uint32 / int64 / float16 / float32 / float64, C or Fortran order (returned as a
// contiguous C-order tensor; uint16 / uint32 widen to int32 / int64). Written files are version
// 1.0, C order, atomically.

#include <ATen/core/Tensor.h>

#include <map>
#include <memory>
#include <string>
#include <string_view>

namespace egom2p {

/// DataError naming `source` on a malformed header or a data size that does not match it.
at::Tensor parse_npy(std::string_view bytes, const std::string& source);
std::string format_npy(const at::Tensor& tensor);

at::Tensor read_npy(const std::string& path);
void write_npy(const std::string& path, const at::Tensor& tensor);

/// The arrays of an .npz archive by name ("arr_0"), stored or deflated.
std::map<std::string, at::Tensor> read_npz(const std::string& path);
/// One array of an .npz (DataError listing the archive's names when it is absent).
at::Tensor read_npz_array(const std::string& path, const std::string& name = "arr_0");
void write_npz(const std::string& path, const std::map<std::string, at::Tensor>& arrays);
/// The same, in memory (an .npz member of a tar shard); `source` names it in errors.
std::map<std::string, at::Tensor> parse_npz(std::shared_ptr<const std::string> bytes, const std::string& source);
std::string format_npz(const std::map<std::string, at::Tensor>& arrays);

/// An .npy, or the `arr_0` (else the only array) of an .npz, by the file's extension.
at::Tensor read_array_file(const std::string& path);

}  // namespace egom2p
