// Tar archives: what Python's tarfile writes in its three formats (ustar, GNU long names, pax
// records) reads back with the names and bytes Python put in; what we write Python reads; a
// header whose size is not a number and a name ustar cannot hold are refused by name.
#include "framework/io/tar_archive.h"

#include "framework/runtime/error.h"
#include "tests/test_support.h"

#include <fmt/format.h>

namespace egom2p {
namespace {
namespace fs = std::filesystem;
using Catch::Contains;

const std::string kLong = std::string(60, 'd') + "/" + std::string(70, 'e') + "/sample_0001.npz";  // 147 bytes

TEST_CASE("tar: Python's ustar, GNU and pax archives read with their names, folders and links skipped", "[unit][tar]") {
  if (!test::python_has("tarfile")) return;
  test::TempDir dir;
  const std::string script = fmt::format(
      "import io, tarfile\n"
      "for fmt, name in [(tarfile.USTAR_FORMAT, 'ustar'), (tarfile.GNU_FORMAT, 'gnu'), (tarfile.PAX_FORMAT, 'pax')]:\n"
      "    with tarfile.open('{0}/' + name + '.tar', 'w', format=fmt) as t:\n"
      "        d = tarfile.TarInfo('folder'); d.type = tarfile.DIRTYPE; t.addfile(d)\n"
      "        for n, body in [('a.npz', b'first'), ('{1}', b'x' * 700)]:\n"
      "            i = tarfile.TarInfo(n); i.size = len(body); t.addfile(i, io.BytesIO(body))\n"
      "        l = tarfile.TarInfo('link'); l.type = tarfile.SYMTYPE; l.linkname = 'a.npz'; t.addfile(l)\n",
      dir.path().string(), kLong);
  REQUIRE(test::run_python(dir.path(), script).exit_code == 0);
  for (const char* name : {"ustar", "gnu", "pax"}) {
    INFO(name);
    const TarReader tar((dir / (std::string(name) + ".tar")).string());
    REQUIRE(tar.members().size() == 2);
    CHECK(tar.members()[0].name == "a.npz");
    CHECK(*tar.read(tar.members()[0]) == "first");
    CHECK(tar.members()[1].name == kLong);
    CHECK(*tar.read(tar.members()[1]) == std::string(700, 'x'));
  }
}

TEST_CASE("tar: what we write Python's tarfile reads, long names through the ustar prefix", "[unit][tar]") {
  if (!test::python_has("tarfile")) return;
  test::TempDir dir;
  const std::string path = (dir / "ours.tar").string();
  {
    TarWriter w(path);
    w.add("a.npz", "first");
    w.add(kLong, std::string(513, 'y'));
    w.add("empty.npz", "");
    w.commit();
  }
  const auto r = test::run_command(
      "/usr/bin/python3 -c \"import tarfile; t = tarfile.open('" + path +
      "'); print([(m.name, m.size, m.mode, m.mtime) for m in t.getmembers()], t.extractfile('a.npz').read())\"");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output,
             Contains("[('a.npz', 5, 420, 0), ('" + kLong + "', 513, 420, 0), ('empty.npz', 0, 420, 0)] b'first'"));
  CHECK(fs::file_size(path) == 512 * (1 + 1 + 1 + 2 + 1 + 2));  // headers, data blocks, the end marker
}

TEST_CASE("tar: a size field that is not a number and a name too long for ustar are named", "[unit][tar][errors]") {
  test::TempDir dir;
  const std::string path = (dir / "t.tar").string();
  {
    TarWriter w(path);
    w.add("a.npz", "abc");
    CHECK_THROWS_WITH(w.add(std::string(120, 'n'), "x"),
                      Contains("t.tar: member name '") && Contains("' is too long for a ustar header"));
    w.commit();
  }
  std::string bytes = test::read_text(path);
  bytes.replace(124, 11, "00000000x03");  // the size field, then a checksum that fits it again
  unsigned sum = 8 * ' ';
  for (size_t i = 0; i < 512; ++i)
    if (i < 148 || i >= 156) sum += static_cast<unsigned char>(bytes[i]);
  const std::string checksum = fmt::format("{:06o}", sum);
  bytes.replace(148, 6, checksum);
  test::write_text(path, bytes);
  CHECK_THROWS_WITH(TarReader(path), Contains("t.tar: the member header at byte 0 has no valid size"));
  test::write_text(path, std::string(100, 'z'));
  CHECK_THROWS_WITH(TarReader(path), Contains("t.tar: not a tar archive (100 bytes)"));
}

}  // namespace
}  // namespace egom2p
