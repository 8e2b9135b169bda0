// The pickler of framework/io/pickle.h: protocol 2, the opcodes torch.save writes.
#include <ATen/ATen.h>

#include <cstring>

#include "framework/io/pickle.h"
#include "framework/runtime/error.h"

namespace egom2p {
namespace {
using K = PickleValue::Kind;

void put_le(std::string& out, uint64_t v, int n) {
  for (int i = 0; i < n; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
}  // namespace

PickleWriter::PickleWriter(std::function<PickleValue(const at::Tensor&)> persistent_id)
    : persistent_id_(std::move(persistent_id)) {}

void PickleWriter::dump(const PickleValue& value) {
  out_ += "\x80\x02";
  write(value);
  out_ += '.';
}

void PickleWriter::write_global(const std::string& module, const std::string& name) {
  out_ += 'c' + module + '\n' + name + '\n';
}

void PickleWriter::write_tensor(const at::Tensor& t) {
  EGOM2P_CHECK(persistent_id_, IoError, "pickle: a tensor without a storage writer");
  write_global("torch._utils", "_rebuild_tensor_v2");
  out_ += '(';
  write(persistent_id_(t));
  out_ += 'Q';
  write(PickleValue::integer(t.storage_offset()));
  std::vector<PickleValue> size, stride;
  for (int64_t s : t.sizes()) size.push_back(PickleValue::integer(s));
  for (int64_t s : t.strides()) stride.push_back(PickleValue::integer(s));
  write(PickleValue::tuple(size));
  write(PickleValue::tuple(stride));
  write(PickleValue::boolean(false));          // requires_grad
  write_global("collections", "OrderedDict");  // backward hooks: none
  out_ += ")R";
  out_ += "tR";
}

void PickleWriter::write(const PickleValue& v) {
  switch (v.kind()) {
    case K::kNone:
      out_ += 'N';
      return;
    case K::kBool:
      out_ += v.as_bool() ? '\x88' : '\x89';
      return;
    case K::kInt: {
      const int64_t i = v.as_int();
      if (i >= 0 && i < 256)
        out_ += 'K', put_le(out_, static_cast<uint64_t>(i), 1);
      else if (i >= INT32_MIN && i <= INT32_MAX)
        out_ += 'J', put_le(out_, static_cast<uint32_t>(i), 4);
      else
        out_ += "\x8a\x08", put_le(out_, static_cast<uint64_t>(i), 8);
      return;
    }
    case K::kFloat: {
      const double d = v.as_real();
      uint64_t bits;
      std::memcpy(&bits, &d, sizeof bits);
      out_ += 'G';
      for (int i = 7; i >= 0; --i) out_.push_back(static_cast<char>((bits >> (8 * i)) & 0xFF));
      return;
    }
    case K::kString:
      out_ += 'X', put_le(out_, v.as_string().size(), 4), out_ += v.as_string();
      return;
    case K::kBytes:  // protocol 2 has no bytes opcode: as _codecs.encode(str, 'latin1'), like
                     // Python
      throw IoError("pickle: bytes values are not written by this pickler");
    case K::kTuple:
    case K::kList: {
      out_ += v.is(K::kTuple) ? '(' : ']';
      if (v.is(K::kList)) out_ += '(';
      for (const PickleValue& item : v.items()) write(item);
      out_ += v.is(K::kTuple) ? 't' : 'e';
      return;
    }
    case K::kDict:
      out_ += "}(";
      for (const auto& [key, value] : v.entries()) write(key), write(value);
      out_ += 'u';
      return;
    case K::kGlobal: {
      const std::string name = v.class_name();
      const size_t dot = name.rfind('.');
      write_global(name.substr(0, dot), name.substr(dot + 1));
      return;
    }
    case K::kObject: {  // cls(*args), then BUILD(state) when it has one (argparse.Namespace)
      const std::string name = v.class_name();
      const size_t dot = name.rfind('.');
      write_global(name.substr(0, dot), name.substr(dot + 1));
      write(v.object_args());
      out_ += 'R';
      if (!v.object_state().is_none()) write(v.object_state()), out_ += 'b';
      return;
    }
    case K::kTensor:
      write_tensor(v.as_tensor());
      return;
    case K::kMark:
      break;
  }
  throw IoError("pickle: a mark is not a value");
}

}  // namespace egom2p
