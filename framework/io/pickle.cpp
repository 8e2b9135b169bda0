#include "framework/io/pickle.h"

#include <ATen/ATen.h>

#include <algorithm>

#include "framework/runtime/error.h"

namespace egom2p {

namespace {
constexpr int kMaxDepth = 200;
}

struct PickleValue::Node {
  Kind kind = Kind::kNone;
  int64_t i = 0;
  double d = 0;
  std::string s;                                             // str, bytes; global module
  std::string name;                                          // global name
  std::vector<PickleValue> items;                            // tuple, list; object: {class, args, state}
  std::vector<std::pair<PickleValue, PickleValue>> entries;  // dict
  at::Tensor tensor;
  int depth = 0;  // nesting below this node, bounded so that nothing recurses without limit
  /// Records that this node holds `child`; DataError past the bound.
  void hold(const Node& child) {
    depth = std::max(depth, child.depth + 1);
    EGOM2P_CHECK(depth <= kMaxDepth, DataError, "pickle nests deeper than {} levels", kMaxDepth);
  }
};

PickleValue::PickleValue() : node_(std::make_shared<Node>()) {}

PickleValue PickleValue::boolean(bool b) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kBool, n->i = b;
  return PickleValue(n);
}
PickleValue PickleValue::integer(int64_t i) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kInt, n->i = i;
  return PickleValue(n);
}
PickleValue PickleValue::real(double d) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kFloat, n->d = d;
  return PickleValue(n);
}
PickleValue PickleValue::string(std::string s) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kString, n->s = std::move(s);
  return PickleValue(n);
}
PickleValue PickleValue::bytes(std::string s) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kBytes, n->s = std::move(s);
  return PickleValue(n);
}
PickleValue PickleValue::tuple(std::vector<PickleValue> items) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kTuple;
  for (const PickleValue& v : items) n->hold(*v.node_);
  n->items = std::move(items);
  return PickleValue(n);
}
PickleValue PickleValue::list(std::vector<PickleValue> items) {
  PickleValue v = tuple(std::move(items));
  v.node_->kind = Kind::kList;
  return v;
}
PickleValue PickleValue::dict() {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kDict;
  return PickleValue(n);
}
PickleValue PickleValue::global(std::string module, std::string name) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kGlobal, n->s = std::move(module), n->name = std::move(name);
  return PickleValue(n);
}
PickleValue PickleValue::object(PickleValue cls, PickleValue args) {
  PickleValue v = tuple({std::move(cls), std::move(args), PickleValue()});
  v.node_->kind = Kind::kObject;
  return v;
}
PickleValue PickleValue::tensor(at::Tensor t) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kTensor, n->tensor = std::move(t);
  return PickleValue(n);
}
PickleValue PickleValue::mark() {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kMark;
  return PickleValue(n);
}

PickleValue::Kind PickleValue::kind() const { return node_->kind; }

namespace {
const char* kind_name(PickleValue::Kind k) {
  using K = PickleValue::Kind;
  switch (k) {
    case K::kNone:
      return "None";
    case K::kBool:
      return "bool";
    case K::kInt:
      return "int";
    case K::kFloat:
      return "float";
    case K::kString:
      return "str";
    case K::kBytes:
      return "bytes";
    case K::kTuple:
      return "tuple";
    case K::kList:
      return "list";
    case K::kDict:
      return "dict";
    case K::kGlobal:
      return "global";
    case K::kObject:
      return "object";
    case K::kTensor:
      return "tensor";
    case K::kMark:
      return "mark";
  }
  return "?";
}
}  // namespace

#define EGOM2P_PICKLE_EXPECT(cond, what) \
  EGOM2P_CHECK(cond, DataError, "expected {} in the pickle, found {}", what, describe())

bool PickleValue::as_bool() const {
  EGOM2P_PICKLE_EXPECT(is(Kind::kBool) || is(Kind::kInt), "a bool");
  return node_->i != 0;
}
int64_t PickleValue::as_int() const {
  EGOM2P_PICKLE_EXPECT(is(Kind::kInt) || is(Kind::kBool), "an int");
  return node_->i;
}
double PickleValue::as_real() const {
  EGOM2P_PICKLE_EXPECT(is(Kind::kInt) || is(Kind::kFloat), "a number");
  return is(Kind::kFloat) ? node_->d : static_cast<double>(node_->i);
}
const std::string& PickleValue::as_string() const {
  EGOM2P_PICKLE_EXPECT(is(Kind::kString) || is(Kind::kBytes), "a string");
  return node_->s;
}
const std::vector<PickleValue>& PickleValue::items() const {
  EGOM2P_PICKLE_EXPECT(is(Kind::kTuple) || is(Kind::kList), "a tuple or list");
  return node_->items;
}
void PickleValue::append(PickleValue v) {
  EGOM2P_PICKLE_EXPECT(is(Kind::kList), "a list");
  EGOM2P_CHECK(!v.same(*this), DataError, "a list that contains itself");
  node_->hold(*v.node_);
  node_->items.push_back(std::move(v));
}
const std::vector<std::pair<PickleValue, PickleValue>>& PickleValue::entries() const {
  EGOM2P_PICKLE_EXPECT(is(Kind::kDict), "a dict");
  return node_->entries;
}
void PickleValue::set_item(PickleValue key, PickleValue value) {
  EGOM2P_PICKLE_EXPECT(is(Kind::kDict), "a dict");
  EGOM2P_CHECK(!value.same(*this) && !key.same(*this), DataError, "a dict that contains itself");
  node_->hold(*key.node_);
  node_->hold(*value.node_);
  if (key.is(Kind::kString) || key.is(Kind::kInt))
    for (auto& [k, v] : node_->entries)
      if (k.kind() == key.kind() && k.node_->s == key.node_->s && k.node_->i == key.node_->i) {
        v = std::move(value);
        return;
      }
  node_->entries.emplace_back(std::move(key), std::move(value));
}
const PickleValue* PickleValue::get(std::string_view key) const {
  for (const auto& [k, v] : entries())
    if (k.is(Kind::kString) && k.node_->s == key) return &v;
  return nullptr;
}
std::string PickleValue::class_name() const {
  if (is(Kind::kObject)) return node_->items[0].class_name();
  EGOM2P_PICKLE_EXPECT(is(Kind::kGlobal), "a class");
  return node_->s + "." + node_->name;
}
const PickleValue& PickleValue::object_args() const {
  EGOM2P_PICKLE_EXPECT(is(Kind::kObject), "an object");
  return node_->items[1];
}
const PickleValue& PickleValue::object_state() const {
  EGOM2P_PICKLE_EXPECT(is(Kind::kObject), "an object");
  return node_->items[2];
}
void PickleValue::set_state(PickleValue state) {
  EGOM2P_PICKLE_EXPECT(is(Kind::kObject), "an object");
  EGOM2P_CHECK(!state.same(*this), DataError, "an object whose state is itself");
  node_->hold(*state.node_);
  node_->items[2] = std::move(state);
}
const PickleValue* PickleValue::attribute(std::string_view name) const {
  if (!is(Kind::kObject) || !object_state().is(Kind::kDict)) return nullptr;
  return object_state().get(name);
}
const at::Tensor& PickleValue::as_tensor() const {
  EGOM2P_PICKLE_EXPECT(is(Kind::kTensor), "a tensor");
  return node_->tensor;
}
std::string PickleValue::describe() const {
  switch (kind()) {
    case Kind::kTuple:
    case Kind::kList:
      return fmt::format("{} of {}", kind_name(kind()), node_->items.size());
    case Kind::kDict:
      return fmt::format("dict of {}", node_->entries.size());
    case Kind::kGlobal:
      return "global " + class_name();
    case Kind::kObject:
      return "object " + class_name();
    case Kind::kString:
      return fmt::format("str '{}'", node_->s.substr(0, 40));
    case Kind::kInt:
      return fmt::format("int {}", node_->i);
    default:
      return kind_name(kind());
  }
}

}  // namespace egom2p
