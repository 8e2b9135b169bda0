#pragma once
// Python's pickle format, read and written without Python, for the files torch.save and
// TorchScript write (protocols 2 to 5). Reading never imports or calls anything: a global is a
// name, and calling one (REDUCE, NEWOBJ) or building an object (BUILD) yields an inert object
// whose class, arguments and state can be read, unless a hook given by the caller turns it into a
// value (torch's tensor rebuilds, OrderedDict). Every read is bounded: a truncated stream, an
// unknown opcode or a malformed one is a DataError naming the opcode and its byte offset.

#include <ATen/core/Tensor.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace egom2p {

class PickleValue {
 public:
  enum class Kind {
    kNone,
    kBool,
    kInt,
    kFloat,
    kString,
    kBytes,
    kTuple,
    kList,
    kDict,
    kGlobal,
    kObject,
    kTensor,
    kMark
  };

  PickleValue();  // None
  static PickleValue boolean(bool b);
  static PickleValue integer(int64_t i);
  static PickleValue real(double d);
  static PickleValue string(std::string s);
  static PickleValue bytes(std::string s);
  static PickleValue tuple(std::vector<PickleValue> items);
  static PickleValue list(std::vector<PickleValue> items = {});
  static PickleValue dict();
  static PickleValue global(std::string module, std::string name);
  /// An instance of class `cls` (a global) made with `args`; its state is set by BUILD.
  static PickleValue object(PickleValue cls, PickleValue args);
  static PickleValue tensor(at::Tensor t);
  static PickleValue mark();

  Kind kind() const;
  bool is(Kind k) const { return kind() == k; }
  bool is_none() const { return is(Kind::kNone); }
  /// Accessors: DataError naming what was expected when the kind differs.
  bool as_bool() const;
  int64_t as_int() const;
  double as_real() const;                         // an int or a float
  const std::string& as_string() const;           // str or bytes
  const std::vector<PickleValue>& items() const;  // tuple or list
  /// Appends to a list (DataError when it would contain itself or nest too deep).
  void append(PickleValue v);
  const std::vector<std::pair<PickleValue, PickleValue>>& entries() const;  // dict, in insertion order
  void set_item(PickleValue key, PickleValue value);
  /// Dict lookup by string key; null when absent.
  const PickleValue* get(std::string_view key) const;
  /// "module.name" of a global, or of an object's class.
  std::string class_name() const;
  const PickleValue& object_args() const;
  const PickleValue& object_state() const;  // None until BUILD
  void set_state(PickleValue state);
  /// A field of an object whose state is a dict (argparse.Namespace): null when absent.
  const PickleValue* attribute(std::string_view name) const;
  const at::Tensor& as_tensor() const;
  /// A short description for error messages ("dict of 3", "argparse.Namespace").
  std::string describe() const;
  /// Same node (containers and objects are shared, as pickle's memo shares them).
  bool same(const PickleValue& other) const { return node_ == other.node_; }

 private:
  struct Node;
  explicit PickleValue(std::shared_ptr<Node> node) : node_(std::move(node)) {}
  std::shared_ptr<Node> node_;
};

struct UnpickleHooks {
  /// BINPERSID / PERSID: the value for a persistent id (torch: a storage). Required when the
  /// stream has persistent ids.
  std::function<PickleValue(const PickleValue& pid)> persistent_load;
  /// REDUCE of a global: a value, or None to keep the inert object.
  std::function<PickleValue(const PickleValue& callable, const PickleValue& args)> reduce;
};

/// Unpickles `data`; `source` names it in errors ("checkpoint.pth: archive/data.pkl").
PickleValue unpickle(std::string_view data, const std::string& source, const UnpickleHooks& hooks = {});

/// Writes values as protocol 2 (as torch.save does); tensors go out through a persistent-id
/// callback that returns the id to store (torch: a storage reference tuple).
class PickleWriter {
 public:
  explicit PickleWriter(std::function<PickleValue(const at::Tensor&)> persistent_id = {});
  void dump(const PickleValue& value);  // one value, then STOP
  const std::string& data() const { return out_; }

 private:
  void write(const PickleValue& v);
  void write_global(const std::string& module, const std::string& name);
  void write_tensor(const at::Tensor& t);
  std::function<PickleValue(const at::Tensor&)> persistent_id_;
  std::string out_;
};

}  // namespace egom2p
