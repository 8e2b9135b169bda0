#include "framework/io/atomic_write.h"
#include "framework/io/file_read.h"
#include "framework/runtime/error.h"
#include "tests/test_support.h"

using namespace egom2p;
namespace fs = std::filesystem;
using egom2p::test::read_text;
using egom2p::test::TempDir;

namespace {
size_t count_entries(const fs::path& dir) {
  return static_cast<size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}
}  // namespace

TEST_CASE("write_file_atomic: replaces the file and leaves no temporary", "[framework][atomic]") {
  TempDir dir;
  const fs::path p = dir / "sub/out.txt";
  write_file_atomic(p, "first");
  write_file_atomic(p, "second");
  CHECK(read_text(p) == "second");
  CHECK(count_entries(p.parent_path()) == 1);
}

TEST_CASE("AtomicFile: nothing appears unless committed", "[framework][atomic]") {
  TempDir dir;
  const fs::path p = dir / "out.txt";
  egom2p::test::write_text(p, "old");
  {
    AtomicFile f(p);
    f.stream() << "half-written";
    CHECK(fs::exists(f.temp_path()));
  }  // abandoned, e.g. by an exception
  CHECK(read_text(p) == "old");
  CHECK(count_entries(dir.path()) == 1);
}

TEST_CASE("AtomicDir: a folder replaces the old one whole", "[framework][atomic]") {
  TempDir dir;
  const fs::path clip = dir / "clips/c0";
  {
    AtomicDir d(clip);
    egom2p::test::write_text(d.temp_path() / "a.txt", "1");
    d.commit();
  }
  {
    AtomicDir d(clip);
    egom2p::test::write_text(d.temp_path() / "b.txt", "2");
    CHECK_FALSE(fs::exists(clip / "b.txt"));  // invisible until commit
    d.commit();
  }
  CHECK(fs::exists(clip / "b.txt"));
  CHECK_FALSE(fs::exists(clip / "a.txt"));
  {
    AtomicDir d(clip);
    egom2p::test::write_text(d.temp_path() / "c.txt", "3");
  }  // not committed: the previous folder stays
  CHECK(fs::exists(clip / "b.txt"));
  CHECK(count_entries(clip.parent_path()) == 1);
}

TEST_CASE("AtomicFile: an unwritable target is an IoError naming it", "[framework][atomic]") {
  TempDir dir;
  egom2p::test::write_text(dir / "file", "x");
  // The parent "folder" is a regular file.
  CHECK_THROWS_AS(write_file_atomic(dir / "file/inside.txt", "y"), IoError);
}

TEST_CASE("read_file: the bytes as written, a missing file is an IoError naming it", "[framework][atomic]") {
  TempDir dir;
  const std::string bytes("a\0b\r\n\xff", 6);
  write_file_atomic(dir / "bin", bytes);
  CHECK(read_file(dir / "bin") == bytes);
  CHECK(read_file_or_empty(dir / "bin") == bytes);
  write_file_atomic(dir / "empty", "");
  CHECK(read_file(dir / "empty").empty());

  CHECK(read_file_or_empty(dir / "absent").empty());
  try {
    read_file(dir / "absent", "its stage did not write it");
    FAIL("no error for a missing file");
  } catch (const IoError& e) {
    const std::string what = e.what();
    CHECK(what.find((dir / "absent").string()) != std::string::npos);
    CHECK(what.find("missing or unreadable (its stage did not write it)") != std::string::npos);
  }
  CHECK_THROWS_WITH(read_file(dir / "absent"), Catch::Matchers::EndsWith("absent: missing or unreadable"));
}
