// The framework's refusals of bad input that no other test reaches: each case builds the bad
// file or argument by hand and checks that the error names it and says what was expected.
#include "framework/clips/clip_store.h"
#include "framework/clips/stream_csv.h"
#include "framework/config/config_node.h"
#include "framework/config/config_reader.h"
#include "framework/io/atomic_write.h"
#include "framework/io/folder_lock.h"
#include "framework/io/mapped_file.h"
#include "framework/io/module_io.h"
#include "framework/io/npy_file.h"
#include "framework/io/pickle.h"
#include "framework/io/tar_archive.h"
#include "framework/io/tensorboard.h"
#include "framework/io/torch_file.h"
#include "framework/io/torchscript_archive.h"
#include "framework/io/zip_archive.h"
#include "framework/runtime/error.h"
#include "framework/tokens/dirichlet_sampler.h"
#include "framework/tokens/sample_stream.h"
#include "framework/tokens/token_database_writer.h"
#include "framework/tokens/token_index.h"
#include "framework/tokens/tokenize_run.h"
#include "framework/util/geometry.h"
#include "tests/test_support.h"

#include <ATen/ATen.h>
#include <sys/resource.h>
#include <torch/nn/modules/linear.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <csignal>

namespace egom2p {
namespace {
namespace fs = std::filesystem;
using Catch::Contains;

TEST_CASE("error paths: stream CSV files, written and read", "[unit][errors]") {
  test::TempDir dir;
  const fs::path path = dir / "cam.csv";
  StreamTable t;
  t.columns = {"x"};
  t.t = {0.0, 0.5};
  t.rows = {{1.0}};
  CHECK_THROWS_WITH(write_stream_csv(path, t), Contains("cam.csv: 2 times for 1 rows"));
  t.rows = {{1.0}, {2.0}};
  t.valid = {true};
  CHECK_THROWS_WITH(write_stream_csv(path, t), Contains("1 valid flags for 2 rows"));
  t.valid = {};
  t.rows = {{1.0}, {2.0, 3.0}};
  CHECK_THROWS_WITH(write_stream_csv(path, t), Contains("row 1 has 2 values for 1 columns"));
  CHECK_THROWS_WITH(read_stream_csv(dir / "none.csv", {"x"}, true, 0), Contains("none.csv: cannot open"));
  const auto read = [&](const std::string& text) {
    test::write_text(path, text);
    return read_stream_csv(path, {"x"}, true, 0);
  };
  CHECK_THROWS_WITH(read(""), Contains("cam.csv: empty, expected the header t,x,valid"));
  CHECK_THROWS_WITH(read("t,x,valid\n0,1\n"), Contains("cam.csv:2: 2 cells, expected 3"));
  CHECK_THROWS_WITH(read("t,x,valid\n0,one,1\n"), Contains("cam.csv:2: column 'x': 'one' is not a number"));
  CHECK_THROWS_WITH(read("t,x,valid\n0,1,2\n"), Contains("cam.csv:2: column 'valid': 2 is not 0 or 1"));
  CHECK_THROWS_WITH(read("t,x,valid\nnan,1,1\n"), Contains("cam.csv:2: column 't': not finite"));
}

TEST_CASE("error paths: clip folders with a missing meta.yaml or file, an absent modality, a bad name",
          "[unit][errors]") {
  test::TempDir dir;
  CHECK_THROWS_WITH(Clip::open(dir.path()), Contains("meta.yaml: missing (not a complete clip)"));
  ClipMeta meta;
  meta.dataset = "demo";
  meta.split = "train";
  meta.clip_id = "c_000001";
  meta.modalities["cam"] = {"cam.csv", 16, 8.0};
  test::write_text(dir / "meta.yaml", format_clip_meta(meta));
  CHECK_THROWS_WITH(Clip::open(dir.path()), Contains("meta.yaml lists cam.csv for 'cam', but the file is missing"));
  test::write_text(dir / "cam.csv", "");
  const Clip clip = Clip::open(dir.path());
  CHECK_THROWS_WITH(clip.file("gaze"), Contains("clip has no 'gaze' (it has: cam)"));
  meta.clip_id = "../escape";
  CHECK_THROWS_WITH(ClipWriter(dir / "store", meta), Contains("clip clip_id: '../escape' is not a valid name"));
  test::write_text(dir / "meta.yaml", "- a list\n");
  CHECK_THROWS_WITH(Clip::open(dir.path()), Contains("meta.yaml:1:1: meta: expected a mapping of keys"));
  test::write_text(dir / "meta.yaml", "? [a, b]\n: 1\n");
  CHECK_THROWS_WITH(Clip::open(dir.path()), Contains("a key must be a plain name"));
}

TEST_CASE("error paths: a folder another process writes is refused, and free again after", "[unit][errors]") {
  test::TempDir dir;
  {
    const FolderLock first(dir / "out", "train");
    // flock(2) locks belong to the open file: a second open, even in this process, is refused.
    CHECK_THROWS_AS(FolderLock(dir / "out", "tokenize"), IoError);
    CHECK_THROWS_WITH(FolderLock(dir / "out", "tokenize"),
                      Contains("another process (pid " + std::to_string(::getpid()) + ")") &&
                          Contains("tokenize needs it to itself"));
  }
  CHECK_NOTHROW(FolderLock(dir / "out", "tokenize"));
  test::write_text(dir / "file", "x");
  CHECK_THROWS_WITH(FolderLock(dir / "file" / "sub", "curate"), Contains("cannot create the output folder"));
}

TEST_CASE("error paths: files that cannot be written, mapped or read", "[unit][errors]") {
  test::TempDir dir;
  test::write_text(dir / "file", "x");
  CHECK_THROWS_WITH(write_file_atomic(dir / "file" / "a.txt", "x"), Contains("cannot create"));
  CHECK_THROWS_WITH(MappedFile((dir / "none.bin").string()), Contains("none.bin"));
  CHECK_THROWS_WITH(file_crc32c((dir / "file").string(), 0, 16), Contains("truncated: 16 bytes expected from byte 0"));
  fs::create_directories(dir / "folder");
  CHECK_THROWS_WITH(MappedFile((dir / "folder").string()), Contains("folder: a folder, expected a file"));
  CHECK_THROWS_WITH(file_crc32c((dir / "folder").string(), 0, 16),
                    Contains("folder: read failed at byte 0: Is a directory"));
  CHECK_THROWS_WITH(read_npz((dir / "none.npz").string()), Contains("none.npz: no such file"));
  CHECK_THROWS_WITH(read_npz((dir / "file").string()), Contains("not an .npz file (not a zip archive)"));
  CHECK_THROWS_WITH(read_array_file((dir / "file.txt").string()), Contains("expected an .npy or .npz file"));
  write_npz((dir / "two.npz").string(), {{"a", at::zeros({2})}, {"b", at::ones({2})}});
  CHECK_THROWS_WITH(read_array_file((dir / "two.npz").string()), Contains("2 arrays and none named arr_0"));
  CHECK_THROWS_WITH(read_npz_array((dir / "two.npz").string(), "c"), Contains("no array 'c' (it has: a, b)"));
  CHECK_THROWS_WITH(write_npy((dir / "c.npy").string(), at::zeros({2}, at::kComplexFloat)),
                    Contains(".npy: tensors of type ComplexFloat are not written"));
  CHECK_THROWS_WITH(ZipReader((dir / "two.npz").string()).read("nothing.npy"), Contains("no entry 'nothing.npy'"));
}

TEST_CASE("error paths: outputs that cannot take their place, weights and tensors that cannot be read or written",
          "[unit][errors]") {
  test::TempDir dir;
  fs::create_directories(dir / "taken" / "inside");  // a non-empty folder where a file goes
  CHECK_THROWS_WITH(write_file_atomic(dir / "taken", "x"), Contains("taken: cannot rename into place"));
  test::write_text(dir / "file", "x");
  CHECK_THROWS_WITH(AtomicDir(dir / "file" / "clip"), Contains("cannot create folder"));
  torch::nn::Linear linear(2, 2);
  CHECK_THROWS_WITH(load_module(*linear, (dir / "none.pt").string()), Contains("none.pt: no such weights file"));
  CHECK_THROWS_WITH(
      write_torch_file((dir / "c.pth").string(), make_state_dict({{"w", at::zeros({2}, at::kComplexFloat)}})),
      Contains("torch file: tensors of type ComplexFloat are not written"));
  CHECK_THROWS_WITH(TensorBoardWriter((dir / "file").string()), Contains("file: cannot create the TensorBoard folder"));
  fs::create_directories(dir / "tb");
  fs::permissions(dir / "tb", fs::perms::owner_read | fs::perms::owner_exec);
  if (::geteuid() != 0)  // root writes anyway
    CHECK_THROWS_WITH(TensorBoardWriter((dir / "tb").string()), Contains("cannot write TensorBoard events"));
  fs::permissions(dir / "tb", fs::perms::owner_all);
}

TEST_CASE("error paths: a full disk (a file size limit) fails the write and leaves no file", "[unit][errors]") {
  test::TempDir dir;
  rlimit before{};
  REQUIRE(::getrlimit(RLIMIT_FSIZE, &before) == 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of the signal
  rlimit small = before;
  small.rlim_cur = 4096;
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &small) == 0);
  const std::string big(64 * 1024, 'x');
  std::string plain_error, zip_error;
  try {
    write_file_atomic(dir / "big.txt", big);
  } catch (const IoError& e) {
    plain_error = e.what();
  }
  try {
    ZipWriter z;
    z.add("archive/data.pkl", big);
    z.write((dir / "big.zip").string());
  } catch (const IoError& e) {
    zip_error = e.what();
  }
  std::string tar_error;
  try {
    TarWriter t((dir / "big.tar").string());
    t.add("a.npz", big);
    t.commit();
  } catch (const IoError& e) {
    tar_error = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &before);
  std::signal(SIGXFSZ, old_handler);
  CHECK_THAT(tar_error, Contains("big.tar: write failed (disk full?)"));
  CHECK_FALSE(fs::exists(dir / "big.tar"));
  CHECK_THAT(plain_error, Contains("big.txt: write failed (disk full?)"));
  CHECK_THAT(zip_error, Contains("big.zip: write failed (disk full?)"));
  CHECK_FALSE(fs::exists(dir / "big.txt"));
  CHECK_FALSE(fs::exists(dir / "big.zip"));
}

TEST_CASE("error paths: .npy headers that are cut short or claim too much", "[unit][errors]") {
  const auto npy = [](const std::string& header, const std::string& data = "") {
    std::string h = header;
    while ((10 + h.size() + 1) % 16) h += ' ';
    h += '\n';
    std::string out = "\x93NUMPY\x01";
    out += '\0';
    out += static_cast<char>(h.size() & 0xFF);
    out += static_cast<char>(h.size() >> 8);
    return out + h + data;
  };
  CHECK_THROWS_WITH(parse_npy(std::string("\x93NUMPY\x02\x00\x10\x00\x00", 11), "a.npy"),
                    Contains("truncated .npy header"));
  CHECK_THROWS_WITH(parse_npy(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (12345678901234,), }"), "a.npy"),
                    Contains(".npy shape '(12345678901234,)' is implausible"));
  CHECK_THROWS_WITH(
      parse_npy(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (1048576, 1048576, 4), }"), "a.npy"),
      Contains("a.npy: implausible .npy shape"));
  CHECK(parse_npy(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }", std::string(8, '\0')), "a.npy")
            .numel() == 2);
}

TEST_CASE("error paths: token sampling and collation refuse what cannot be sampled", "[unit][errors]") {
  SamplerConfig c;
  c.alphas = {};
  CHECK_THROWS_WITH(DirichletSampler(c, {"rgb", "cam"}), Contains("sampler.alphas: empty"));
  CHECK_THROWS_WITH(dataset_probabilities({3, -1}, "size"), Contains("dataset size -1 is negative"));
  TokenSample s;
  s.tokens = {at::arange(4)};
  s.selection = {ModalitySelection{{0, 1, 2}, {3}}};
  CHECK_THROWS_WITH(collate({s}, 4, 4, 2), Contains("collate: a sample of 1 modalities, expected 2"));
  CHECK_THROWS_WITH(collate({s}, 2, 4, 1), Contains("collate: a selection exceeds the budgets 2 / 4"));
  CHECK(collate({s}, 3, 1, 1).input_mask.sum().item<int64_t>() == 3);
  struct OneClip final : TokenSource {
    int64_t num_modalities() const override { return 1; }
    std::vector<int64_t> dataset_sizes() const override { return {1}; }
    std::vector<at::Tensor> tokens(int64_t, int64_t) const override { return {at::arange(4)}; }
  } source;
  const DirichletSampler sampler(SamplerConfig{}, {"rgb"});
  const SampleStream stream(source, sampler, 1);
  CHECK_THROWS_WITH(stream.batch(0, 2, 2, 2), Contains("sample stream: rank 2 of world 2, batch 2"));
  CHECK(stream.batch(0, 2, 1, 2).input_mask.size(0) == 2);
}

TEST_CASE("error paths: pickles that build impossible values", "[unit][errors]") {
  const auto error_of = [](const std::string& bytes) {
    try {
      (void)unpickle(bytes, "p.pkl", {});
    } catch (const DataError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error_of(std::string("\x80\x02]q\x00h\x00"
                                  "a.",
                                  9)),
             Contains("p.pkl: bad pickle at byte 7 (opcode 0x61): a list that contains itself"));
  CHECK_THAT(error_of(std::string("\x80\x02}q\x00X\x01\x00\x00\x00"
                                  "ah\x00s.",
                                  15)),
             Contains("a dict that contains itself"));
  CHECK_THAT(error_of(std::string("\x80\x02]X\x01\x00\x00\x00"
                                  "aK\x01s.",
                                  13)),
             Contains("SETITEM on a list"));
  CHECK_THAT(error_of(std::string("\x80\x02K\x01K\x02"
                                  "b.",
                                  8)),
             Contains("BUILD on a int 1"));
  CHECK_THAT(error_of("L123456789012345678901234567890L\n."),
             Contains("LONG '123456789012345678901234567890' is not a 64-bit integer"));
  CHECK_THAT(error_of(std::string("\x80\x04K\x01K\x02\x93.", 8)), Contains("STACK_GLOBAL of non-strings"));
  // An object (NEWOBJ of a class) memoized, fetched back and given to BUILD as its own state.
  CHECK_THAT(error_of(std::string("\x80\x02"
                                  "c__main__\nX\n)\x81q\x00h\x00"
                                  "b.",
                                  22)),
             Contains("an object whose state is itself"));
  const PickleValue one = unpickle(std::string("\x80\x02K\x01.", 5), "p.pkl", {});
  CHECK_THROWS_WITH(one.as_string(),
                    Contains("expected a string in the pickle, found int 1") || Contains("in the pickle, found int 1"));
}

TEST_CASE("error paths: empty archives and token files of another database", "[unit][errors]") {
  test::TempDir dir;
  ZipWriter().write((dir / "empty.pth").string());
  CHECK_THROWS_WITH(read_torch_pickle((dir / "empty.pth").string()), Contains("empty.pth: not a PyTorch zip file"));
  TokenChunkIndex index;
  index.ids = {"a"};
  index.rows = {{0, 0}};
  write_token_index((dir / "index-00000.bin").string(), index, 2);
  CHECK_THROWS_WITH(read_token_index((dir / "index-00000.bin").string(), 3),
                    Contains("index-00000.bin: indexes 2 modalities, the manifest lists 3"));
  CHECK_THROWS_WITH(dataset_probabilities({3}, "by_size"),
                    Contains("sampler.dataset_weighting: 'by_size' is none of size, uniform, log_size"));
  fs::create_directories(dir / "clip" / "meta.yaml");  // a folder where the file should be
  CHECK_THROWS_WITH(read_clip_meta(dir / "clip" / "meta.yaml"), Contains("meta.yaml: cannot be read"));
}

TEST_CASE("error paths: what the pickler cannot write, archives that are not what they claim", "[unit][errors]") {
  test::TempDir dir;
  PickleWriter plain;  // no storage writer
  CHECK_THROWS_WITH(plain.dump(PickleValue::tensor(at::zeros({2}))), Contains("a tensor without a storage writer"));
  PickleWriter w;
  CHECK_THROWS_WITH(w.dump(PickleValue::bytes("ab")), Contains("bytes values are not written by this pickler"));
  PickleWriter m;
  CHECK_THROWS_WITH(m.dump(PickleValue::mark()), Contains("a mark is not a value"));
  // A TorchScript-shaped archive whose data.pkl is an int; a call of _rebuild_tensor_v2 with one argument.
  PickleWriter one;
  one.dump(PickleValue::integer(7));
  ZipWriter z;
  z.add("archive/data.pkl", one.data());
  z.add("archive/constants.pkl", one.data());
  z.add("archive/version", "3\n");
  z.write((dir / "int.jit").string());
  CHECK_THROWS_WITH(read_script_archive((dir / "int.jit").string()),
                    Contains("int.jit: the archive's data.pkl holds int 7, not a scripted module"));
  ZipWriter r;
  r.add("archive/data.pkl",
        "\x80\x02"
        "ctorch._utils\n_rebuild_tensor_v2\nK\x01\x85R.");
  r.add("archive/version", "3\n");
  r.write((dir / "rebuild.pth").string());
  CHECK_THROWS_WITH(read_torch_pickle((dir / "rebuild.pth").string()),
                    Contains("_rebuild_tensor_v2 with (1) arguments") || Contains("_rebuild_tensor_v2 with"));
  // numpy's deflated .npz with its first entry's deflate stream overwritten.
  std::string npz = test::read_text(fs::path(EGOM2P_SOURCE_DIR) / "tests/fixtures/official/reader_compressed.npz");
  npz.replace(90, 6, std::string(6, '\xff'));
  test::write_text(dir / "corrupt.npz", npz);
  CHECK_THROWS_WITH(read_npz((dir / "corrupt.npz").string()),
                    Contains("entry tokens.npy: corrupt deflate data (0 of 368 bytes inflated)"));
  ZipWriter many;
  for (int i = 0; i < 65536; ++i) many.add("archive/" + std::to_string(i), "");
  CHECK_THROWS_WITH(many.write((dir / "many.zip").string()),
                    Contains("65536 entries (zip64 writing is not supported)"));
}

TEST_CASE("error paths: torch.save calls with arguments no PyTorch writes", "[unit][errors]") {
  test::TempDir dir;
  using V = PickleValue;
  const auto saved = [&](const V& root) {
    PickleWriter w([](const at::Tensor& t) {
      return V::tuple({V::string("storage"), V::global("torch", "FloatStorage"), V::string("0"), V::string("cpu"),
                       V::integer(t.numel())});
    });
    w.dump(root);
    ZipWriter z;
    z.add("archive/data.pkl", w.data());
    z.add("archive/data/0", std::string(12, '\0'));
    z.add("archive/version", "3\n");
    const std::string path = (dir / "case.pth").string();
    z.write(path);
    try {
      (void)read_torch_pickle(path);
    } catch (const DataError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const auto call = [](const std::string& module, const std::string& name, std::vector<V> args) {
    return V::object(V::global(module, name), V::tuple(std::move(args)));
  };
  const V storage = V::tensor(at::zeros({3}));
  const auto ints = [](std::vector<int64_t> xs) {
    std::vector<V> v;
    for (int64_t x : xs) v.push_back(V::integer(x));
    return V::tuple(v);
  };
  CHECK_THAT(saved(call("torch._utils", "_rebuild_tensor_v2", {storage, V::integer(0), ints({-3}), ints({1})})),
             Contains("tensor size has a negative entry -3"));
  CHECK_THAT(saved(call("torch._utils", "_rebuild_tensor_v2", {storage, V::integer(0), ints({3}), ints({1, 1})})),
             Contains("tensor of 1 sizes and 2 strides"));
  CHECK_THAT(
      saved(call("torch._utils", "_rebuild_tensor_v2", {storage, V::integer(0), ints({int64_t{1} << 41}), ints({1})})),
      Contains("implausible tensor size"));
  CHECK_THAT(saved(call("collections", "OrderedDict", {V::list({ints({1})})})),
             Contains("OrderedDict item of tuple of 1"));
  CHECK_THAT(saved(call("torch._utils", "_rebuild_parameter", {V::integer(1)})),
             Contains("torch._utils._rebuild_parameter of tuple of 1"));
  CHECK_THAT(saved(call("torch._tensor", "_rebuild_from_type_v2", {V::integer(1)})),
             Contains("torch._tensor._rebuild_from_type_v2 of tuple of 1"));
}

TEST_CASE("error paths: token databases and samples that cannot be made", "[unit][errors]") {
  test::TempDir dir;
  TokenModalityInfo wide;
  wide.name = "rgb";
  wide.layout = {{4}, 70000};
  CHECK_THROWS_WITH(TokenDatabaseWriter((dir / "db").string(), {wide}, 4, "clips"),
                    Contains("modality rgb: 70000 codes do not fit the database's uint16 tokens"));
  fs::create_directories(dir / "clips");
  CHECK_THROWS_WITH(tokenize_clip_store((dir / "clips").string(), (dir / "db").string(), {}, {}),
                    Contains("tokenize: no tokenizers configured"));
  TokenizerBinding binding;  // never used: the store is refused first
  binding.info = wide;
  CHECK_THROWS_WITH(tokenize_clip_store((dir / "clips").string(), (dir / "db").string(), {binding}, {}),
                    Contains("clips: no datasets (run egom2p curate first)"));
  fs::create_directories(dir / "clips" / "demo" / "train");
  CHECK_THROWS_WITH(tokenize_clip_store((dir / "clips").string(), (dir / "db").string(), {binding}, {}),
                    Contains("no clips in splits train, val of datasets demo"));
  CHECK_FALSE(fs::exists(dir / "db"));                      // refused before anything is written
  fs::create_directories(dir / "locked" / ".egom2p.lock");  // a folder where the lock file goes
  CHECK_THROWS_WITH(FolderLock(dir / "locked", "train"), Contains("cannot open .egom2p.lock"));
}

TEST_CASE("error paths: degenerate rotations and alignments", "[unit][errors]") {
  CHECK_THROWS_WITH(geometry::rotation_from_6d(geometry::Vector6d::Zero()),
                    Contains("6D rotation has a zero first column"));
  CHECK_THROWS_WITH(geometry::umeyama_alignment(Eigen::Matrix3Xd::Zero(3, 4), Eigen::Matrix3Xd::Zero(3, 5), true),
                    Contains("alignment: 4 source vs 5 target points"));
}

TEST_CASE("error paths: config files whose base or root is not what a config needs", "[unit][errors]") {
  test::TempDir dir;
  const auto load = [&](const std::string& text) {
    test::write_text(dir / "c.yaml", text);
    return load_config_file((dir / "c.yaml").string());
  };
  CHECK_THROWS_WITH(load("- 1\n- 2\n"), Contains("c.yaml:1:1: <root>: a config file must be a map of keys"));
  CHECK_THROWS_WITH(load("base: {a: 1}\n"), Contains("base: expected a file name or a list of them"));
  CHECK_THROWS_WITH(load("base: [[a.yaml]]\n"), Contains("base: expected a file name, got"));
  ConfigNode section = parse_config_text("a: 1\n", "c.yaml");
  CHECK_THROWS_WITH(apply_config_override(section, "a.b=2"), Contains("a: is '1' (set at c.yaml:1:4), not a section"));
  ConfigNode scalar = parse_config_text("5\n", "c.yaml");
  CHECK_THROWS_WITH(apply_config_override(scalar, "a=2"), Contains("a: cannot set a key inside"));
  struct Empty {
    void visit(ConfigVisitor&) {}
  } empty;
  CHECK_THROWS_WITH(ConfigReader::read(parse_config_text("5\n", "c.yaml"), empty),
                    Contains("a config must be a map of keys"));
}

}  // namespace
}  // namespace egom2p
