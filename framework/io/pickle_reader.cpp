// The unpickler of framework/io/pickle.h: a stack machine over the opcodes of protocols 0 to 5 that
// torch.save, TorchScript and numpy use, every read bounded by the data.
#include <cstring>
#include <unordered_map>

#include "framework/io/pickle.h"
#include "framework/runtime/error.h"

namespace egom2p {
namespace {

using K = PickleValue::Kind;

class Unpickler {
 public:
  Unpickler(std::string_view data, const UnpickleHooks& hooks) : data_(data), hooks_(hooks) {}
  PickleValue run();
  size_t offset() const { return op_offset_; }
  unsigned char opcode() const { return opcode_; }

 private:
  bool step(unsigned char op);  // false: an opcode it does not know
  bool step_control(unsigned char op);
  bool step_number(unsigned char op);
  bool step_text(unsigned char op);
  bool step_container(unsigned char op);
  bool step_memo(unsigned char op);
  bool step_object(unsigned char op);

  const char* take(size_t n) {
    if (n > data_.size() - pos_) throw DataError(fmt::format("truncated ({} more bytes needed)", n));
    const char* p = data_.data() + pos_;
    pos_ += n;
    return p;
  }
  template <class T>
  T le(size_t n) {
    const auto* p = reinterpret_cast<const unsigned char*>(take(n));
    T v = 0;
    for (size_t i = 0; i < n; ++i) v |= static_cast<T>(static_cast<T>(p[i]) << (8 * i));
    return v;
  }
  std::string line() {
    const size_t end = data_.find('\n', pos_);
    if (end == std::string_view::npos) throw DataError("truncated (a text field has no end of line)");
    std::string s(data_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return s;
  }
  std::string sized(uint64_t n) {
    if (n > data_.size() - pos_) throw DataError(fmt::format("truncated (a {}-byte string)", n));
    return std::string(take(static_cast<size_t>(n)), static_cast<size_t>(n));
  }
  PickleValue pop() {
    if (stack_.empty() || (!marks_.empty() && stack_.size() <= marks_.back())) throw DataError("stack underflow");
    PickleValue v = stack_.back();
    stack_.pop_back();
    return v;
  }
  PickleValue& top() {
    if (stack_.empty()) throw DataError("stack underflow");
    return stack_.back();
  }
  std::vector<PickleValue> pop_mark() {
    if (marks_.empty()) throw DataError("no MARK to pop to");
    const size_t m = marks_.back();
    marks_.pop_back();
    std::vector<PickleValue> items(stack_.begin() + static_cast<std::ptrdiff_t>(m), stack_.end());
    stack_.resize(m);
    return items;
  }
  void push(PickleValue v) { stack_.push_back(std::move(v)); }
  void memo_put(uint64_t key) { memo_[key] = top(); }
  void memo_get(uint64_t key) {
    const auto it = memo_.find(key);
    if (it == memo_.end()) throw DataError(fmt::format("memo key {} was never stored", key));
    push(it->second);
  }
  int64_t long_bytes(uint64_t n);
  void reduce(PickleValue callable, PickleValue args);
  void build();
  void set_items(PickleValue& dict, const std::vector<PickleValue>& kv);
  void append_items(PickleValue& list, std::vector<PickleValue> values);
  void persistent(PickleValue pid) {
    if (!hooks_.persistent_load) throw DataError("persistent id without a loader for it");
    push(hooks_.persistent_load(pid));
  }

  std::string_view data_;
  const UnpickleHooks& hooks_;
  size_t pos_ = 0, op_offset_ = 0;
  unsigned char opcode_ = 0;
  std::vector<PickleValue> stack_;
  std::vector<size_t> marks_;
  std::unordered_map<uint64_t, PickleValue> memo_;
  bool stopped_ = false;
};

int64_t Unpickler::long_bytes(uint64_t n) {
  if (n > 8) throw DataError(fmt::format("a {}-byte integer (more than 64 bits)", n));
  if (n == 0) return 0;
  const auto* p = reinterpret_cast<const unsigned char*>(take(static_cast<size_t>(n)));
  uint64_t v = 0;
  for (uint64_t i = 0; i < n; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  if (n < 8 && (p[n - 1] & 0x80)) v |= ~uint64_t{0} << (8 * n);  // sign-extend
  int64_t out;
  std::memcpy(&out, &v, sizeof out);
  return out;
}

/// Protocol 2's bytes: _codecs.encode(text, 'latin1'), each code point below 256 one byte.
PickleValue latin1_bytes(const std::string& utf8) {
  std::string out;
  for (size_t i = 0; i < utf8.size(); ++i) {
    const auto c = static_cast<unsigned char>(utf8[i]);
    if (c < 0x80) {
      out.push_back(static_cast<char>(c));
    } else if ((c & 0xE0) == 0xC0 && i + 1 < utf8.size() && c <= 0xC3) {
      out.push_back(static_cast<char>(((c & 0x1F) << 6) | (static_cast<unsigned char>(utf8[++i]) & 0x3F)));
    } else {
      throw DataError("_codecs.encode of a character beyond latin-1");
    }
  }
  return PickleValue::bytes(std::move(out));
}

void Unpickler::reduce(PickleValue callable, PickleValue args) {
  if (!args.is(K::kTuple)) throw DataError("REDUCE arguments are not a tuple");
  if (callable.is(K::kGlobal) && callable.class_name() == "_codecs.encode" && args.items().size() == 2 &&
      args.items()[0].is(K::kString) && args.items()[1].is(K::kString) && args.items()[1].as_string() == "latin1")
    return push(latin1_bytes(args.items()[0].as_string()));
  if (hooks_.reduce) {
    PickleValue v = hooks_.reduce(callable, args);
    if (!v.is_none()) return push(std::move(v));
  }
  push(PickleValue::object(std::move(callable), std::move(args)));
}

void Unpickler::build() {
  PickleValue state = pop();
  PickleValue& target = top();
  if (target.is(K::kObject)) return target.set_state(std::move(state));
  // A dict subclass (OrderedDict with _metadata) or a tensor's state: nothing to keep.
  if (target.is(K::kDict) || target.is(K::kTensor)) return;
  throw DataError(fmt::format("BUILD on a {}", target.describe()));
}

void Unpickler::set_items(PickleValue& dict, const std::vector<PickleValue>& kv) {
  if (kv.size() % 2) throw DataError("SETITEMS with an odd number of values");
  if (dict.is(K::kObject)) return;  // a dict subclass we keep inert
  if (!dict.is(K::kDict)) throw DataError(fmt::format("SETITEM on a {}", dict.describe()));
  for (size_t i = 0; i < kv.size(); i += 2) dict.set_item(kv[i], kv[i + 1]);
}

void Unpickler::append_items(PickleValue& list, std::vector<PickleValue> values) {
  if (list.is(K::kObject)) return;  // a list subclass we keep inert
  if (!list.is(K::kList)) throw DataError(fmt::format("APPEND on a {}", list.describe()));
  for (PickleValue& v : values) list.append(std::move(v));
}

PickleValue Unpickler::run() {
  while (!stopped_) {
    op_offset_ = pos_;
    opcode_ = static_cast<unsigned char>(*take(1));
    if (!step(opcode_)) throw DataError(fmt::format("unknown or unsupported opcode 0x{:02x}", opcode_));
  }
  if (stack_.size() != 1 || !marks_.empty()) throw DataError("STOP with a malformed stack");
  return stack_.back();
}

bool Unpickler::step(unsigned char op) {
  return step_control(op) || step_number(op) || step_text(op) || step_container(op) || step_memo(op) || step_object(op);
}

// The protocol, frame, stop and stack opcodes.
bool Unpickler::step_control(unsigned char op) {
  switch (op) {
    case 0x80:
      take(1);
      return true;  // PROTO
    case 0x95:
      take(8);
      return true;  // FRAME: frames are only a hint
    case '.':
      stopped_ = true;
      return true;  // STOP
    case '(':
      marks_.push_back(stack_.size());
      return true;  // MARK
    case '0':
      pop();
      return true;  // POP
    case '1':
      pop_mark();
      return true;  // POP_MARK
    case '2':
      push(top());
      return true;  // DUP
    default:
      return false;
  }
}

// None, booleans, integers and floats.
bool Unpickler::step_number(unsigned char op) {
  switch (op) {
    case 'N':
      push(PickleValue());
      return true;
    case 0x88:
      push(PickleValue::boolean(true));
      return true;
    case 0x89:
      push(PickleValue::boolean(false));
      return true;
    case 'J':
      push(PickleValue::integer(static_cast<int32_t>(le<uint32_t>(4))));
      return true;
    case 'K':
      push(PickleValue::integer(le<uint32_t>(1)));
      return true;
    case 'M':
      push(PickleValue::integer(le<uint32_t>(2)));
      return true;
    case 0x8a:
      push(PickleValue::integer(long_bytes(le<uint64_t>(1))));
      return true;  // LONG1
    case 0x8b: {    // LONG4
      const auto n = le<uint32_t>(4);
      push(PickleValue::integer(long_bytes(n)));
      return true;
    }
    case 'I': {  // INT (text; "01" / "00" are True / False)
      const std::string s = line();
      if (s == "01" || s == "00") return push(PickleValue::boolean(s == "01")), true;
      try {
        push(PickleValue::integer(std::stoll(s)));
      } catch (const std::exception&) {
        throw DataError(fmt::format("INT '{}' is not an integer", s.substr(0, 40)));
      }
      return true;
    }
    case 'L': {  // LONG (text, "123L")
      std::string s = line();
      if (!s.empty() && s.back() == 'L') s.pop_back();
      try {
        push(PickleValue::integer(std::stoll(s)));
      } catch (const std::exception&) {
        throw DataError(fmt::format("LONG '{}' is not a 64-bit integer", s.substr(0, 40)));
      }
      return true;
    }
    case 'G': {  // BINFLOAT, big-endian
      const auto* p = reinterpret_cast<const unsigned char*>(take(8));
      uint64_t bits = 0;
      for (int i = 0; i < 8; ++i) bits = (bits << 8) | p[i];
      double d;
      std::memcpy(&d, &bits, sizeof d);
      push(PickleValue::real(d));
      return true;
    }
    case 'F': {
      const std::string s = line();
      try {
        push(PickleValue::real(std::stod(s)));
      } catch (const std::exception&) {
        throw DataError(fmt::format("FLOAT '{}' is not a number", s.substr(0, 40)));
      }
      return true;
    }
    default:
      return false;
  }
}

// Strings (str) and bytes.
bool Unpickler::step_text(unsigned char op) {
  switch (op) {
    case 'X':
      push(PickleValue::string(sized(le<uint32_t>(4))));
      return true;  // BINUNICODE
    case 0x8c:
      push(PickleValue::string(sized(le<uint32_t>(1))));
      return true;  // SHORT_BINUNICODE
    case 0x8d:
      push(PickleValue::string(sized(le<uint64_t>(8))));
      return true;  // BINUNICODE8
    case 'V':
      push(PickleValue::string(line()));
      return true;  // UNICODE (raw)
    case 'T':
      push(PickleValue::bytes(sized(le<uint32_t>(4))));
      return true;  // BINSTRING
    case 'U':
      push(PickleValue::bytes(sized(le<uint32_t>(1))));
      return true;  // SHORT_BINSTRING
    case 'B':
      push(PickleValue::bytes(sized(le<uint32_t>(4))));
      return true;  // BINBYTES
    case 'C':
      push(PickleValue::bytes(sized(le<uint32_t>(1))));
      return true;  // SHORT_BINBYTES
    case 0x8e:
      push(PickleValue::bytes(sized(le<uint64_t>(8))));
      return true;  // BINBYTES8
    case 0x96:
      push(PickleValue::bytes(sized(le<uint64_t>(8))));
      return true;  // BYTEARRAY8
    case 'S': {     // STRING: a quoted repr
      std::string s = line();
      if (s.size() >= 2 && (s.front() == '\'' || s.front() == '"') && s.back() == s.front())
        s = s.substr(1, s.size() - 2);
      push(PickleValue::bytes(std::move(s)));
      return true;
    }
    default:
      return false;
  }
}

// Tuples, lists, sets and dicts.
bool Unpickler::step_container(unsigned char op) {
  switch (op) {
    case ')':
      push(PickleValue::tuple({}));
      return true;
    case 0x85: {
      auto a = pop();
      push(PickleValue::tuple({a}));
      return true;
    }
    case 0x86: {
      auto b = pop(), a = pop();
      push(PickleValue::tuple({a, b}));
      return true;
    }
    case 0x87: {
      auto c = pop(), b = pop(), a = pop();
      push(PickleValue::tuple({a, b, c}));
      return true;
    }
    case 't':
      push(PickleValue::tuple(pop_mark()));
      return true;
    case ']':
      push(PickleValue::list());
      return true;
    case 'l':
      push(PickleValue::list(pop_mark()));
      return true;
    case 0x8f:
      push(PickleValue::list());
      return true;  // EMPTY_SET (as a list)
    case 0x91:
      push(PickleValue::list(pop_mark()));
      return true;  // FROZENSET
    case '}':
      push(PickleValue::dict());
      return true;
    case 'd': {
      const auto kv = pop_mark();
      PickleValue d = PickleValue::dict();
      set_items(d, kv);
      push(d);
      return true;
    }
    case 'a': {
      auto v = pop();
      append_items(top(), {v});
      return true;
    }
    case 'e':
    case 0x90: {
      auto vs = pop_mark();
      append_items(top(), std::move(vs));
      return true;
    }  // APPENDS, ADDITEMS
    case 's': {
      auto v = pop(), k = pop();
      set_items(top(), {k, v});
      return true;
    }
    case 'u': {
      auto kv = pop_mark();
      set_items(top(), kv);
      return true;
    }
    default:
      return false;
  }
}

// The memo: PUT and GET in their forms.
bool Unpickler::step_memo(unsigned char op) {
  switch (op) {
    case 'q':
      memo_put(le<uint32_t>(1));
      return true;  // BINPUT
    case 'r':
      memo_put(le<uint32_t>(4));
      return true;  // LONG_BINPUT
    case 0x94:
      memo_put(memo_.size());
      return true;  // MEMOIZE
    case 'h':
      memo_get(le<uint32_t>(1));
      return true;  // BINGET
    case 'j':
      memo_get(le<uint32_t>(4));
      return true;  // LONG_BINGET
    case 'p':
    case 'g': {  // PUT, GET (text)
      const std::string s = line();
      uint64_t key = 0;
      try {
        key = std::stoull(s);
      } catch (const std::exception&) {
        throw DataError(fmt::format("memo key '{}' is not a number", s.substr(0, 40)));
      }
      op == 'p' ? memo_put(key) : memo_get(key);
      return true;
    }
    default:
      return false;
  }
}

// Globals, calls (REDUCE, NEWOBJ), BUILD and persistent ids.
bool Unpickler::step_object(unsigned char op) {
  switch (op) {
    case 'c': {  // GLOBAL "module\nname\n"
      std::string module = line();
      push(PickleValue::global(std::move(module), line()));
      return true;
    }
    case 0x93: {  // STACK_GLOBAL
      const PickleValue name = pop(), module = pop();
      if (!name.is(K::kString) || !module.is(K::kString)) throw DataError("STACK_GLOBAL of non-strings");
      push(PickleValue::global(module.as_string(), name.as_string()));
      return true;
    }
    case 'R': {
      auto args = pop(), callable = pop();
      reduce(std::move(callable), std::move(args));
      return true;
    }
    case 0x81: {
      auto args = pop(), cls = pop();
      reduce(std::move(cls), std::move(args));
      return true;
    }  // NEWOBJ
    case 0x92: {
      pop();
      auto args = pop(), cls = pop();
      reduce(std::move(cls), std::move(args));
      return true;
    }  // NEWOBJ_EX
    case 'b':
      build();
      return true;
    case 'Q':
      persistent(pop());
      return true;  // BINPERSID
    case 'P':
      persistent(PickleValue::string(line()));
      return true;  // PERSID
    default:
      return false;
  }
}

}  // namespace

PickleValue unpickle(std::string_view data, const std::string& source, const UnpickleHooks& hooks) {
  Unpickler u(data, hooks);
  try {
    return u.run();
  } catch (const DataError& e) {
    throw DataError(
        fmt::format("{}: bad pickle at byte {} (opcode 0x{:02x}): {}", source, u.offset(), u.opcode(), e.what()));
  }
}

}  // namespace egom2p
