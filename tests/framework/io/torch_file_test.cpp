// The PyTorch / NumPy file readers and writers on files PyTorch and numpy wrote
// (tests/fixtures/official/make_fixtures.py --readers-only), with the values stated by hand, and
// on broken files.
#include "framework/io/torch_file.h"

#include <ATen/ATen.h>

#include <fstream>

#include "framework/io/npy_file.h"
#include "framework/io/pickle.h"
#include "framework/io/zip_archive.h"
#include "framework/runtime/error.h"
#include "tests/test_support.h"

namespace {
using namespace egom2p;
using egom2p::test::TempDir;
using K = PickleValue::Kind;

std::string fixture(const std::string& name) {
  return std::string(EGOM2P_SOURCE_DIR) + "/tests/fixtures/official/" + name;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_bytes(const std::string& path, const std::string& data) { std::ofstream(path, std::ios::binary) << data; }

const at::Tensor& tensor(const PickleValue& root, const char* key) {
  REQUIRE(root.get(key));
  return root.get(key)->as_tensor();
}

}  // namespace

TEST_CASE("torch.save files of protocols 2 and 4 read with every value kind", "[torch_file]") {
  for (const char* name : {"reader_cases.pth", "reader_cases_p4.pth"}) {
    INFO(name);
    const PickleValue r = read_torch_pickle(fixture(name));
    const std::vector<int64_t> ints = {
        0, 1, -1, 255, 256, 65535, 65536, -(int64_t{1} << 31), int64_t{1} << 31, int64_t{1} << 62, INT64_MIN};
    REQUIRE(r.get("ints")->items().size() == ints.size());
    for (size_t i = 0; i < ints.size(); ++i) CHECK(r.get("ints")->items()[i].as_int() == ints[i]);
    CHECK(r.get("float")->as_real() == 3.25);
    CHECK(r.get("tiny")->as_real() == -1e-300);
    CHECK(r.get("str")->as_string() == "h\xc3\xa9llo");
    CHECK(r.get("bytes")->as_string() == std::string("ab\0c", 4));
    CHECK(r.get("none")->is_none());
    CHECK(r.get("t")->as_bool());
    CHECK_FALSE(r.get("f")->as_bool());
    CHECK(r.get("tuple")->items()[1].items()[1].as_int() == 3);
    CHECK(r.get("nested")->get("a")->items()[1].get("b")->as_int() == 2);
    CHECK(at::equal(tensor(r, "f32"), at::arange(12, at::kFloat).reshape({3, 4})));
    CHECK(tensor(r, "f64").scalar_type() == at::kDouble);
    CHECK(tensor(r, "f64")[0].item<double>() == 0.1);
    CHECK(tensor(r, "bf16").scalar_type() == at::kBFloat16);
    CHECK(tensor(r, "bf16")[1].item<float>() == -2.25f);
    CHECK(tensor(r, "f16")[1].item<float>() == 65504.0f);
    CHECK(tensor(r, "i64")[0].item<int64_t>() == -5);
    CHECK(tensor(r, "i32")[0].item<int64_t>() == INT32_MIN);
    CHECK(tensor(r, "i16")[0].item<int64_t>() == -300);
    CHECK(tensor(r, "i8")[1].item<int64_t>() == 127);
    CHECK(tensor(r, "u8")[1].item<int64_t>() == 255);
    CHECK(tensor(r, "bool").scalar_type() == at::kBool);
    CHECK(tensor(r, "bool")[2].item<bool>());
    CHECK(at::equal(tensor(r, "rows"), at::arange(4, 12, at::kFloat).reshape({2, 4})));  // a view at offset 4
    CHECK(tensor(r, "transposed").strides() == at::IntArrayRef({1, 3}));
    CHECK(at::equal(tensor(r, "transposed"), at::arange(6, at::kFloat).reshape({2, 3}).t()));
    CHECK(tensor(r, "shared_a").data_ptr() == static_cast<int64_t*>(tensor(r, "shared_b").data_ptr()) + 1);
    CHECK(tensor(r, "empty").sizes() == at::IntArrayRef({0, 3}));
    CHECK(tensor(r, "scalar").dim() == 0);
    CHECK(tensor(r, "scalar").item<float>() == 7.0f);
    CHECK(at::equal(tensor(r, "param"), at::ones({2})));
    CHECK(r.get("ns")->class_name() == "argparse.Namespace");
    CHECK(r.get("ns")->attribute("name")->as_string() == "n");
    CHECK(r.get("npscalar")->class_name() == "numpy.core.multiarray.scalar");  // inert: its fields can be read
    CHECK(r.get("od")->entries()[0].first.as_string() == "b");                 // OrderedDict keeps its order
  }
}

TEST_CASE("What this writer writes reads back, ties and views kept", "[torch_file]") {
  TempDir tmp;
  const at::Tensor base = at::arange(10, at::kFloat);
  PickleValue root = PickleValue::dict();
  root.set_item(
      PickleValue::string("state"),
      make_state_dict({{"a", base}, {"b", base.narrow(0, 2, 3)}, {"c", at::ones({2, 2}, at::kBFloat16).t()}}));
  root.set_item(PickleValue::string("args"), make_namespace({{"model", PickleValue::string("m")},
                                                             {"lr", PickleValue::real(1e-4)},
                                                             {"big", PickleValue::integer(int64_t{1} << 40)}}));
  const std::string path = (tmp / "x.pth").string();
  write_torch_file(path, root);
  const PickleValue r = read_torch_pickle(path);
  const PickleValue& state = *r.get("state");
  CHECK(at::equal(state.get("a")->as_tensor(), base));
  CHECK(at::equal(state.get("b")->as_tensor(), at::arange(2, 5, at::kFloat)));
  CHECK(state.get("b")->as_tensor().data_ptr() == static_cast<float*>(state.get("a")->as_tensor().data_ptr()) + 2);
  CHECK(state.get("c")->as_tensor().scalar_type() == at::kBFloat16);
  CHECK(r.get("args")->attribute("big")->as_int() == int64_t{1} << 40);
  CHECK(r.get("args")->attribute("lr")->as_real() == 1e-4);
  CHECK(torch_archive_records(path) ==
        std::vector<std::string>{"data.pkl", "data/0", "data/1", "version", "byteorder"});
}

TEST_CASE(".npy and .npz files numpy wrote, and ours that numpy reads", "[torch_file]") {
  CHECK(at::equal(read_npy(fixture("reader_f64_fortran.npy")), at::arange(6, at::kDouble).reshape({2, 3})));
  const at::Tensor u16 = read_npy(fixture("reader_u16.npy"));
  CHECK(u16.scalar_type() == at::kInt);
  CHECK(u16[2].item<int64_t>() == 65535);
  CHECK(at::equal(read_npy(fixture("reader_i8_3d.npy")), at::arange(-4, 4, at::kChar).reshape({2, 2, 2})));
  CHECK_THROWS_WITH(read_npy(fixture("reader_big_endian.npy")), Catch::Contains("big-endian arrays are not read"));
  const auto npz = read_npz(fixture("reader_compressed.npz"));  // deflated members
  CHECK(at::equal(npz.at("tokens"), at::arange(30, at::kLong)));
  CHECK_FALSE(npz.at("mask")[1].item<bool>());
  CHECK_THROWS_WITH(read_npz_array(fixture("reader_compressed.npz")),
                    Catch::Contains("no array 'arr_0' (it has: mask, tokens)"));
  TempDir tmp;
  const std::string path = (tmp / "t.npz").string();
  write_npz(path, {{"arr_0", at::arange(6, at::kInt).reshape({2, 3})}});
  CHECK(at::equal(read_npz_array(path), at::arange(6, at::kInt).reshape({2, 3})));
  const auto py = egom2p::test::run_command("/usr/bin/python3 -c \"import numpy as n; a = n.load('" + path +
                                            "')['arr_0']; assert a.dtype == n.int32 and a.shape == (2, 3) and "
                                            "a[1, 2] == 5; print('ok')\"");
  INFO(py.output);
  CHECK(py.exit_code == 0);
}

TEST_CASE("Broken archives and pickles are DataErrors that name the file and what is wrong", "[torch_file]") {
  TempDir tmp;
  const std::string good = bytes_of(fixture("reader_cases.pth"));
  const std::string cut = (tmp / "cut.pth").string();
  write_bytes(cut, good.substr(0, good.size() / 2));
  CHECK_THROWS_AS(read_torch_pickle(cut), DataError);
  CHECK_THROWS_WITH(read_torch_pickle(cut), Catch::Contains("cut.pth") && Catch::Contains("not a zip archive"));
  const std::string text = (tmp / "text.pth").string();
  write_bytes(text, "not a checkpoint\n");
  CHECK_THROWS_WITH(read_torch_pickle(text), Catch::Contains("text.pth: not a PyTorch zip file"));
  CHECK_THROWS_AS(read_torch_pickle((tmp / "none.pth").string()), IoError);

  auto archive = [&](const std::string& name, const std::string& pickle, const std::string& storage,
                     const char* order) {
    ZipWriter z;
    z.add("archive/data.pkl", pickle);
    if (!storage.empty()) z.add("archive/data/0", storage);
    z.add("archive/version", "3\n");
    z.add("archive/byteorder", order);
    const std::string path = (tmp / name).string();
    z.write(path);
    return path;
  };
  CHECK_THROWS_WITH(read_torch_pickle(archive("op.pth", std::string("\x80\x02\xff", 3), "", "little")),
                    Catch::Contains("op.pth: archive/data.pkl: bad pickle at byte 2 (opcode 0xff)") &&
                        Catch::Contains("unknown or unsupported opcode"));
  CHECK_THROWS_WITH(read_torch_pickle(archive("trunc.pth",
                                              std::string("\x80\x02X\x10\x00\x00\x00"
                                                          "ab",
                                                          9),
                                              "", "little")),
                    Catch::Contains("truncated"));
  CHECK_THROWS_WITH(read_torch_pickle(archive("big.pth", "\x80\x02N.", "", "big")),
                    Catch::Contains("byte order 'big'"));
  // A float32 tensor of 8 elements over a storage that says 8 but holds 4 bytes, then one that
  // says 2 elements for a [3] tensor.
  PickleWriter w([](const at::Tensor& t) {
    return PickleValue::tuple({PickleValue::string("storage"), PickleValue::global("torch", "FloatStorage"),
                               PickleValue::string("0"), PickleValue::string("cpu"),
                               PickleValue::integer(t.numel() - 1)});
  });
  w.dump(PickleValue::tensor(at::zeros({3})));
  CHECK_THROWS_WITH(read_torch_pickle(archive("short.pth", w.data(), std::string(8, '\0'), "little")),
                    Catch::Contains("storage shorter than its tensor (2 elements, the tensor of size [3] at "
                                    "offset 0 needs 3)"));
  CHECK_THROWS_WITH(read_torch_pickle(archive("bytes.pth", w.data(), std::string(4, '\0'), "little")),
                    Catch::Contains("storage 0 holds 4 bytes, 2 elements of Float need 8"));
}

TEST_CASE("The unpickler keeps classes inert and bounds nesting", "[torch_file]") {
  // os.system('x') as a pickle: GLOBAL os system, then REDUCE with ('x',). Never called.
  const std::string call(
      "\x80\x02"
      "cos\nsystem\n"
      "X\x01\x00\x00\x00"
      "x\x85R.",
      22);
  const PickleValue v = unpickle(call, "call");
  CHECK(v.is(K::kObject));
  CHECK(v.class_name() == "os.system");
  CHECK(v.object_args().items()[0].as_string() == "x");
  std::string deep = "\x80\x02";
  for (int i = 0; i < 300; ++i) deep += "]";
  for (int i = 0; i < 299; ++i) deep += "a";
  deep += ".";
  CHECK_THROWS_WITH(unpickle(deep, "deep"), Catch::Contains("nests deeper than 200 levels"));
  CHECK_THROWS_WITH(unpickle(std::string("\x80\x02q\x00.", 5), "empty"), Catch::Contains("stack underflow"));
  CHECK_THROWS_WITH(unpickle(std::string("\x80\x02h\x05.", 5), "memo"), Catch::Contains("memo key 5 was never stored"));
  CHECK_THROWS_WITH(unpickle(std::string("\x80\x02\x8a\x09", 4) + std::string(9, '\x01') + ".", "long"),
                    Catch::Contains("more than 64 bits"));
}
