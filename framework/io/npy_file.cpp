#include "framework/io/npy_file.h"

#include <ATen/ATen.h>

#include <cstring>
#include <filesystem>

#include "framework/io/atomic_write.h"
#include "framework/io/file_read.h"
#include "framework/io/zip_archive.h"
#include "framework/runtime/error.h"

namespace egom2p {
namespace {

struct NpyHeader {
  c10::ScalarType dtype = at::kFloat;
  c10::ScalarType stored = at::kFloat;  // before widening unsigned types
  bool fortran = false;
  std::vector<int64_t> shape;
};

/// The value after `'key':` in the header's dict literal, up to the next top-level comma.
std::string header_field(const std::string& header, const std::string& key, const std::string& source) {
  const size_t k = header.find("'" + key + "'");
  EGOM2P_CHECK(k != std::string::npos, DataError, "{}: .npy header has no '{}' ({})", source, key, header);
  size_t p = header.find(':', k);
  EGOM2P_CHECK(p != std::string::npos, DataError, "{}: .npy header: '{}' has no value", source, key);
  ++p;
  while (p < header.size() && header[p] == ' ') ++p;
  size_t end = p;
  if (end < header.size() && header[end] == '(') {
    end = header.find(')', end);
    EGOM2P_CHECK(end != std::string::npos, DataError, "{}: .npy header: unclosed shape", source);
    return header.substr(p, end - p + 1);
  }
  while (end < header.size() && header[end] != ',' && header[end] != '}') ++end;
  return header.substr(p, end - p);
}

/// numpy's type codes: the dtype stored, and the one read (unsigned 16 / 32 bits widen).
struct NpyType {
  const char* code;
  c10::ScalarType stored, out;
};
constexpr NpyType kNpyTypes[] = {
    {"b1", at::kBool, at::kBool},   {"u1", at::kByte, at::kByte},    {"i1", at::kChar, at::kChar},
    {"i2", at::kShort, at::kShort}, {"u2", at::kShort, at::kInt},    {"i4", at::kInt, at::kInt},
    {"u4", at::kInt, at::kLong},    {"i8", at::kLong, at::kLong},    {"f2", at::kHalf, at::kHalf},
    {"f4", at::kFloat, at::kFloat}, {"f8", at::kDouble, at::kDouble}};

c10::ScalarType descr_type(std::string d, const std::string& source, c10::ScalarType& stored) {
  if (d.size() >= 2 && (d.front() == '\'' || d.front() == '"')) d = d.substr(1, d.size() - 2);
  EGOM2P_CHECK(d.size() >= 2 && d[0] != '>', DataError, "{}: dtype '{}' (big-endian arrays are not read)", source, d);
  const std::string code = d.substr(1);
  for (const NpyType& e : kNpyTypes)
    if (code == e.code) return stored = e.stored, e.out;
  throw DataError(fmt::format("{}: dtype '{}' is not read (bool, u1, i1, i2, u2, i4, u4, i8, f2, f4, f8)", source, d));
}

std::vector<int64_t> parse_shape(const std::string& s, const std::string& source) {
  EGOM2P_CHECK(s.size() >= 2 && s.front() == '(' && s.back() == ')', DataError, "{}: .npy shape '{}'", source, s);
  std::vector<int64_t> shape;
  std::string num;
  for (char c : s.substr(1)) {
    if (c >= '0' && c <= '9') {
      num += c;
      EGOM2P_CHECK(num.size() < 13, DataError, "{}: .npy shape '{}' is implausible", source, s);
    } else if (c == ',' || c == ')') {
      if (!num.empty()) shape.push_back(std::stoll(num));
      num.clear();
    } else {
      EGOM2P_CHECK(c == ' ' || c == 'L', DataError, "{}: .npy shape '{}'", source, s);
    }
  }
  return shape;
}

NpyHeader parse_header(const std::string& header, const std::string& source) {
  NpyHeader h;
  h.dtype = descr_type(header_field(header, "descr", source), source, h.stored);
  const std::string fortran = header_field(header, "fortran_order", source);
  EGOM2P_CHECK(fortran == "True" || fortran == "False", DataError, "{}: fortran_order '{}'", source, fortran);
  h.fortran = fortran == "True";
  h.shape = parse_shape(header_field(header, "shape", source), source);
  return h;
}

/// The descr numpy writes for a dtype: '|' for single bytes, little-endian '<' otherwise.
std::string descr_of(c10::ScalarType t) {
  for (const NpyType& e : kNpyTypes)
    if (e.stored == t && e.out == t) return (c10::elementSize(t) == 1 ? "|" : "<") + std::string(e.code);
  throw IoError(fmt::format(".npy: tensors of type {} are not written", c10::toString(t)));
}

}  // namespace

at::Tensor parse_npy(std::string_view bytes, const std::string& source) {
  EGOM2P_CHECK(bytes.size() >= 10 && std::memcmp(bytes.data(), "\x93NUMPY", 6) == 0, DataError,
               "{}: not a .npy file (no \\x93NUMPY magic)", source);
  const auto major = static_cast<unsigned char>(bytes[6]);
  EGOM2P_CHECK(major >= 1 && major <= 3, DataError, "{}: .npy version {} (1 to 3 are read)", source, major);
  const size_t len_size = major == 1 ? 2 : 4;
  EGOM2P_CHECK(bytes.size() >= 8 + len_size, DataError, "{}: truncated .npy header", source);
  size_t header_len = 0;
  for (size_t i = 0; i < len_size; ++i)
    header_len |= static_cast<size_t>(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
  const size_t data_at = 8 + len_size + header_len;
  EGOM2P_CHECK(data_at <= bytes.size(), DataError, "{}: truncated .npy header ({} bytes claimed)", source, header_len);
  const NpyHeader h = parse_header(std::string(bytes.substr(8 + len_size, header_len)), source);
  int64_t numel = 1;
  for (int64_t d : h.shape) {
    numel *= d;
    EGOM2P_CHECK(numel <= (int64_t{1} << 40), DataError, "{}: implausible .npy shape", source);
  }
  const auto item = static_cast<int64_t>(c10::elementSize(h.stored));
  EGOM2P_CHECK(static_cast<int64_t>(bytes.size() - data_at) == numel * item, DataError,
               "{}: .npy data is {} bytes, its header (shape [{}], {}) needs {}", source, bytes.size() - data_at,
               fmt::join(h.shape, ", "), c10::toString(h.stored), numel * item);
  std::vector<int64_t> stored_shape = h.shape;
  if (h.fortran) std::reverse(stored_shape.begin(), stored_shape.end());
  at::Tensor t = at::empty(stored_shape, at::TensorOptions().dtype(h.stored));
  if (numel > 0) std::memcpy(t.data_ptr(), bytes.data() + data_at, static_cast<size_t>(numel * item));
  if (h.stored != h.dtype) {  // unsigned 16 / 32 bits: reinterpret, then widen without sign
    const int64_t bits = item * 8;
    t = t.to(h.dtype).bitwise_and((int64_t{1} << bits) - 1);
  }
  if (h.fortran) {
    std::vector<int64_t> order;
    for (int64_t i = t.dim() - 1; i >= 0; --i) order.push_back(i);
    t = t.permute(order).contiguous();
  }
  return t;
}

std::string format_npy(const at::Tensor& tensor) {
  const at::Tensor t = tensor.cpu().contiguous();
  std::string shape;
  for (int64_t d : t.sizes()) shape += (shape.empty() ? "" : ", ") + std::to_string(d);
  if (t.dim() == 1) shape += ",";
  std::string header =
      fmt::format("{{'descr': '{}', 'fortran_order': False, 'shape': ({}), }}", descr_of(t.scalar_type()), shape);
  // numpy pads the header with spaces so that the data starts on a 64-byte boundary.
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY\x01";
  out.push_back('\0');
  out.push_back(static_cast<char>(header.size() & 0xFF));
  out.push_back(static_cast<char>(header.size() >> 8));
  out += header;
  out.append(static_cast<const char*>(t.data_ptr()), t.numel() * t.element_size());
  return out;
}

at::Tensor read_npy(const std::string& path) {
  EGOM2P_CHECK(std::filesystem::is_regular_file(path), IoError, "{}: no such file", path);
  return parse_npy(read_file(path), path);
}

void write_npy(const std::string& path, const at::Tensor& tensor) { write_file_atomic(path, format_npy(tensor)); }

namespace {
std::map<std::string, at::Tensor> npz_arrays(const ZipReader& zip) {
  std::map<std::string, at::Tensor> out;
  for (const ZipEntry& e : zip.entries()) {
    std::string name = e.name;
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".npy") == 0) name.resize(name.size() - 4);
    out[name] = parse_npy(zip.read(e), zip.path() + ": " + e.name);
  }
  return out;
}
}  // namespace

std::map<std::string, at::Tensor> read_npz(const std::string& path) {
  EGOM2P_CHECK(std::filesystem::is_regular_file(path), IoError, "{}: no such file", path);
  EGOM2P_CHECK(looks_like_zip(path), DataError, "{}: not an .npz file (not a zip archive)", path);
  return npz_arrays(ZipReader(path));
}

std::map<std::string, at::Tensor> parse_npz(std::shared_ptr<const std::string> bytes, const std::string& source) {
  EGOM2P_CHECK(bytes->size() >= 4 && bytes->compare(0, 4, "PK\x03\x04") == 0, DataError,
               "{}: not an .npz file (not a zip archive)", source);
  return npz_arrays(ZipReader(source, std::move(bytes)));
}

at::Tensor read_npz_array(const std::string& path, const std::string& name) {
  const auto arrays = read_npz(path);
  const auto it = arrays.find(name);
  if (it != arrays.end()) return it->second;
  std::string names;
  for (const auto& [n, a] : arrays) names += (names.empty() ? "" : ", ") + n;
  throw DataError(fmt::format("{}: no array '{}' (it has: {})", path, name, names.empty() ? "none" : names));
}

namespace {
ZipWriter npz_writer(const std::map<std::string, at::Tensor>& arrays) {
  ZipWriter zip;
  for (const auto& [name, t] : arrays) zip.add(name + ".npy", format_npy(t));
  return zip;
}
}  // namespace

void write_npz(const std::string& path, const std::map<std::string, at::Tensor>& arrays) {
  npz_writer(arrays).write(path);
}

std::string format_npz(const std::map<std::string, at::Tensor>& arrays) { return npz_writer(arrays).bytes("npz"); }

at::Tensor read_array_file(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".npz") {
    const std::map<std::string, at::Tensor> arrays = read_npz(path);
    if (arrays.size() == 1) return arrays.begin()->second;
    const auto it = arrays.find("arr_0");
    if (it != arrays.end()) return it->second;
    throw DataError(fmt::format("{}: {} arrays and none named arr_0: which one is meant?", path, arrays.size()));
  }
  EGOM2P_CHECK(ext == ".npy", UsageError, "{}: expected an .npy or .npz file", path);
  return read_npy(path);
}

}  // namespace egom2p
