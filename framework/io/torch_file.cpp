#include "framework/io/torch_file.h"

#include <ATen/ATen.h>

#include <cstring>
#include <fstream>
#include <map>
#include <unordered_map>

#include "framework/io/zip_archive.h"
#include "framework/runtime/error.h"

namespace egom2p {
namespace {

using K = PickleValue::Kind;

/// torch.save's storage classes (torch.<name>) and the dtypes they hold, read and written.
struct StorageType {
  const char* name;
  c10::ScalarType dtype;
};
constexpr StorageType kStorageTypes[] = {{"FloatStorage", at::kFloat}, {"DoubleStorage", at::kDouble},
                                         {"HalfStorage", at::kHalf},   {"BFloat16Storage", at::kBFloat16},
                                         {"LongStorage", at::kLong},   {"IntStorage", at::kInt},
                                         {"ShortStorage", at::kShort}, {"CharStorage", at::kChar},
                                         {"ByteStorage", at::kByte},   {"BoolStorage", at::kBool}};

c10::ScalarType storage_dtype(const std::string& storage_class) {
  for (const StorageType& t : kStorageTypes)
    if (storage_class == std::string("torch.") + t.name) return t.dtype;
  throw DataError(
      fmt::format("storage of type {} (supported: float32, float64, float16, bfloat16, int64, int32, int16, "
                  "int8, uint8, bool)",
                  storage_class));
}

std::string storage_class(c10::ScalarType dtype) {
  for (const StorageType& t : kStorageTypes)
    if (t.dtype == dtype) return t.name;
  throw IoError(fmt::format("torch file: tensors of type {} are not written", c10::toString(dtype)));
}

/// The archive's top folder ("archive/", "checkpoint-main/"): every torch zip has one.
std::string archive_prefix(const ZipReader& zip) {
  EGOM2P_CHECK(!zip.entries().empty(), DataError, "{}: an empty zip archive (not a PyTorch file)", zip.path());
  const std::string& first = zip.entries().front().name;
  const size_t slash = first.find('/');
  EGOM2P_CHECK(slash != std::string::npos, DataError,
               "{}: not a PyTorch file (zip entry '{}' is not inside the archive's folder)", zip.path(), first);
  return first.substr(0, slash + 1);
}

std::vector<int64_t> int_list(const PickleValue& v, const char* what) {
  std::vector<int64_t> out;
  for (const PickleValue& x : v.items()) out.push_back(x.as_int());
  for (int64_t x : out) EGOM2P_CHECK(x >= 0, DataError, "tensor {} has a negative entry {}", what, x);
  return out;
}

/// _rebuild_tensor_v2(storage, offset, size, stride, ...): a view of the storage, bounds checked.
PickleValue rebuild_tensor(const PickleValue& args) {
  const auto& a = args.items();
  EGOM2P_CHECK(a.size() >= 4 && a[0].is(K::kTensor), DataError, "_rebuild_tensor_v2 with {} arguments",
               args.describe());
  const at::Tensor& storage = a[0].as_tensor();
  const int64_t offset = a[1].as_int();
  const std::vector<int64_t> size = int_list(a[2], "size"), stride = int_list(a[3], "stride");
  EGOM2P_CHECK(size.size() == stride.size(), DataError, "tensor of {} sizes and {} strides", size.size(),
               stride.size());
  int64_t last = offset, numel = 1;
  for (size_t i = 0; i < size.size(); ++i) {
    EGOM2P_CHECK(size[i] < (int64_t{1} << 40) && stride[i] < (int64_t{1} << 40), DataError, "implausible tensor size");
    numel *= size[i];
    if (size[i] > 0) last += (size[i] - 1) * stride[i];
  }
  EGOM2P_CHECK(offset >= 0 && (numel == 0 || last < storage.numel()), DataError,
               "storage shorter than its tensor ({} elements, the tensor of size [{}] at offset {} "
               "needs {})",
               storage.numel(), fmt::join(size, ", "), offset, last + 1);
  if (numel == 0) return PickleValue::tensor(at::empty(size, storage.options()));
  return PickleValue::tensor(storage.as_strided(size, stride, offset));
}

PickleValue ordered_dict(const PickleValue& args) {
  PickleValue d = PickleValue::dict();
  if (!args.items().empty())
    for (const PickleValue& kv : args.items()[0].items()) {
      EGOM2P_CHECK(kv.items().size() == 2, DataError, "OrderedDict item of {}", kv.describe());
      d.set_item(kv.items()[0], kv.items()[1]);
    }
  return d;
}

PickleValue torch_reduce(const PickleValue& callable, const PickleValue& args) {
  if (!callable.is(K::kGlobal)) return {};
  const std::string name = callable.class_name();
  if (name == "torch._utils._rebuild_tensor_v2" || name == "torch._utils._rebuild_tensor") return rebuild_tensor(args);
  if (name == "torch._utils._rebuild_parameter" || name == "torch._utils._rebuild_parameter_with_state") {
    EGOM2P_CHECK(!args.items().empty() && args.items()[0].is(K::kTensor), DataError, "{} of {}", name, args.describe());
    return args.items()[0];
  }
  if (name == "torch._tensor._rebuild_from_type_v2") {  // (func, type, func_args, state)
    EGOM2P_CHECK(args.items().size() >= 3, DataError, "{} of {}", name, args.describe());
    return torch_reduce(args.items()[0], args.items()[2]);
  }
  if (name == "collections.OrderedDict") return ordered_dict(args);
  return {};
}

class StorageLoader {
 public:
  StorageLoader(const ZipReader& zip, std::string prefix) : zip_(zip), prefix_(std::move(prefix)) {}
  PickleValue operator()(const PickleValue& pid) {
    const auto& p = pid.items();
    EGOM2P_CHECK(p.size() >= 5 && p[0].is(K::kString) && p[0].as_string() == "storage", DataError,
                 "persistent id {} is not a storage reference", pid.describe());
    const std::string& key = p[2].as_string();
    const auto cached = cache_.find(key);
    if (cached != cache_.end()) return cached->second;
    const c10::ScalarType dtype = storage_dtype(p[1].class_name());
    const int64_t numel = p[4].as_int();
    const std::string name = prefix_ + key;
    const ZipEntry* entry = zip_.find(name);
    EGOM2P_CHECK(entry, DataError, "{}: no entry '{}' in the archive", zip_.path(), name);
    const auto item = static_cast<int64_t>(c10::elementSize(dtype));
    const auto bytes = static_cast<int64_t>(entry->size);
    EGOM2P_CHECK(numel >= 0 && bytes >= numel * item && bytes <= (int64_t{1} << 40), DataError,
                 "storage {} holds {} bytes, {} elements of {} need {}", key, bytes, numel, c10::toString(dtype),
                 numel * item);
    zip_.check_size(*entry);
    // Read straight into the tensor's memory: a 1.6 GB checkpoint is not copied twice.
    at::Tensor raw = at::empty({bytes}, at::TensorOptions().dtype(at::kByte));
    zip_.read_into(*entry, raw.data_ptr());
    return cache_[key] = PickleValue::tensor(raw.narrow(0, 0, numel * item).view(dtype));
  }

 private:
  const ZipReader& zip_;
  std::string prefix_;
  std::unordered_map<std::string, PickleValue> cache_;
};

}  // namespace

std::vector<std::string> torch_archive_records(const std::string& path) {
  const ZipReader zip(path);
  const std::string prefix = archive_prefix(zip);
  std::vector<std::string> out;
  for (const ZipEntry& e : zip.entries())
    if (e.name.rfind(prefix, 0) == 0) out.push_back(e.name.substr(prefix.size()));
  return out;
}

std::string read_torch_record(const std::string& path, const std::string& record) {
  const ZipReader zip(path);
  const ZipEntry* entry = zip.find(archive_prefix(zip) + record);
  return entry ? zip.read(*entry) : std::string();
}

PickleValue read_torch_pickle(const std::string& path, const std::string& pickle_name) {
  if (!looks_like_zip(path)) {
    std::ifstream probe(path, std::ios::binary);
    EGOM2P_CHECK(probe.good(), IoError, "{}: cannot open", path);
    throw DataError(
        fmt::format("{}: not a PyTorch zip file (torch.save of PyTorch >= 1.6 writes one; an older "
                    "file can be re-saved with torch.save in Python)",
                    path));
  }
  const ZipReader zip(path);
  const std::string prefix = archive_prefix(zip);
  if (const ZipEntry* order = zip.find(prefix + "byteorder")) {
    const std::string value = zip.read(*order);
    EGOM2P_CHECK(value == "little", DataError, "{}: byte order '{}' (only little-endian files are read)", path, value);
  }
  const std::string source = path + ": " + prefix + pickle_name;
  EGOM2P_CHECK(zip.find(prefix + pickle_name), DataError, "{}: no {} in the archive (not a {} file)", path,
               prefix + pickle_name, pickle_name == "data.pkl" ? "torch.save" : "TorchScript");
  const std::string data = zip.read(prefix + pickle_name);
  // TorchScript keeps the constants' storages in constants/, every other pickle's in data/.
  StorageLoader storages(zip, prefix + (pickle_name == "constants.pkl" ? "constants/" : "data/"));
  UnpickleHooks hooks;
  hooks.persistent_load = [&](const PickleValue& pid) { return storages(pid); };
  hooks.reduce = torch_reduce;
  return unpickle(data, source, hooks);
}

void write_torch_file(const std::string& path, const PickleValue& root) {
  ZipWriter zip;
  std::unordered_map<const void*, std::string> keys;
  std::vector<std::pair<std::string, std::string>> storages;
  PickleWriter writer([&](const at::Tensor& tensor) {
    const at::Tensor t = tensor.cpu();
    const c10::Storage& s = t.storage();
    auto it = keys.find(s.unsafeGetStorageImpl());
    if (it == keys.end()) {
      it = keys.emplace(s.unsafeGetStorageImpl(), std::to_string(keys.size())).first;
      storages.emplace_back(it->second, std::string(static_cast<const char*>(s.data()), s.nbytes()));
    }
    const auto item = static_cast<int64_t>(c10::elementSize(t.scalar_type()));
    return PickleValue::tuple({PickleValue::string("storage"),
                               PickleValue::global("torch", storage_class(t.scalar_type())),
                               PickleValue::string(it->second), PickleValue::string("cpu"),
                               PickleValue::integer(static_cast<int64_t>(s.nbytes()) / item)});
  });
  writer.dump(root);
  zip.add("archive/data.pkl", writer.data());
  for (auto& [key, bytes] : storages) zip.add("archive/data/" + key, std::move(bytes));
  zip.add("archive/version", "3\n");
  zip.add("archive/byteorder", "little");
  zip.write(path);
}

PickleValue make_namespace(const std::vector<std::pair<std::string, PickleValue>>& fields) {
  PickleValue state = PickleValue::dict();
  for (const auto& [name, value] : fields) state.set_item(PickleValue::string(name), value);
  PickleValue ns = PickleValue::object(PickleValue::global("argparse", "Namespace"), PickleValue::tuple({}));
  ns.set_state(state);
  return ns;
}

PickleValue make_state_dict(const std::vector<std::pair<std::string, at::Tensor>>& tensors) {
  std::vector<PickleValue> items;
  for (const auto& [name, t] : tensors)
    items.push_back(PickleValue::tuple({PickleValue::string(name), PickleValue::tensor(t)}));
  return PickleValue::object(PickleValue::global("collections", "OrderedDict"),
                             PickleValue::tuple({PickleValue::list(std::move(items))}));
}

}  // namespace egom2p
