// Zip archives whose directory lies, built byte by byte from the zip specification (APPNOTE 4.3,
// 4.5.3: local header, central header, zip64 extra field, end records): each is refused with an
// error naming the file and the entry, before anything is allocated for it.
#include "framework/io/torch_file.h"
#include "framework/io/zip_archive.h"
#include "framework/runtime/error.h"
#include "tests/test_support.h"

namespace egom2p {
namespace {
using Catch::Contains;

template <class T>
void put(std::string& s, T v) {
  for (size_t i = 0; i < sizeof(T); ++i) s.push_back(static_cast<char>((static_cast<uint64_t>(v) >> (8 * i)) & 0xFF));
}

/// What the central header of the archive's one entry claims.
struct Claim {
  uint16_t method = 0;
  uint32_t crc = 0;
  uint32_t compressed = 0;
  uint32_t size = 0;
  std::string extra;       // the central header's extra field
  bool listed = true;      // false: the directory lists no entry at all
  bool zip64_end = false;  // the end record defers to a zip64 end record (here a bad one)
};

/// A local header of entry "a" followed by `data`, then the directory of `claim`.
std::string archive(const std::string& data, const Claim& claim) {
  std::string z;
  put<uint32_t>(z, 0x04034b50);
  for (const uint16_t v : {uint16_t{20}, uint16_t{0}, claim.method, uint16_t{0}, uint16_t{0}}) put<uint16_t>(z, v);
  for (uint32_t v : {claim.crc, claim.compressed, claim.size}) put<uint32_t>(z, v);
  put<uint16_t>(z, 1);
  put<uint16_t>(z, 0);
  z += "a" + data;
  const size_t directory = z.size();
  if (claim.listed) {
    put<uint32_t>(z, 0x02014b50);
    for (const uint16_t v : {uint16_t{20}, uint16_t{20}, uint16_t{0}, claim.method, uint16_t{0}, uint16_t{0}})
      put<uint16_t>(z, v);
    for (uint32_t v : {claim.crc, claim.compressed, claim.size}) put<uint32_t>(z, v);
    for (uint16_t v : {uint16_t{1}, static_cast<uint16_t>(claim.extra.size()), uint16_t{0}, uint16_t{0}, uint16_t{0}})
      put<uint16_t>(z, v);
    put<uint32_t>(z, 0);  // external attributes
    put<uint32_t>(z, 0);  // local header offset
    z += "a" + claim.extra;
  }
  const size_t directory_size = z.size() - directory;
  if (claim.zip64_end) {  // the locator points at byte 0, a local header, not a zip64 end record
    put<uint32_t>(z, 0x07064b50);
    put<uint32_t>(z, 0);
    put<uint64_t>(z, 0);
    put<uint32_t>(z, 1);
  }
  put<uint32_t>(z, 0x06054b50);
  put<uint16_t>(z, 0);
  put<uint16_t>(z, 0);
  const uint16_t count = claim.zip64_end ? 0xFFFF : claim.listed ? 1 : 0;
  put<uint16_t>(z, count);
  put<uint16_t>(z, count);
  put<uint32_t>(z, static_cast<uint32_t>(directory_size));
  put<uint32_t>(z, static_cast<uint32_t>(directory));
  put<uint16_t>(z, 0);
  return z;
}

/// A zip64 extra field (header id 1) holding `bytes` of its values.
std::string zip64_extra(const std::string& bytes) {
  std::string e;
  put<uint16_t>(e, 1);
  put<uint16_t>(e, static_cast<uint16_t>(bytes.size()));
  return e + bytes;
}

std::string read_entry(const std::string& path) { return ZipReader(path).read("a"); }

TEST_CASE("zip damage: directories that claim what the file cannot hold", "[unit][errors]") {
  test::TempDir dir;
  const std::string path = (dir / "damaged.zip").string();
  const auto write = [&](const std::string& data, const Claim& claim) { test::write_text(path, archive(data, claim)); };

  SECTION("the hand-built archive itself reads") {
    write("xyz", {0, 0xeb8eba67, 3, 3, "", true, false});  // zlib.crc32(b"xyz")
    CHECK(read_entry(path) == "xyz");
    write("xyz", {0, 0, 3, 3, "", true, false});
    CHECK_THROWS_WITH(read_entry(path), Contains("damaged.zip: entry a: CRC mismatch"));
  }
  SECTION("a zip64 size whose extra field is too short for it") {
    write("", {0, 0, 0, 0xFFFFFFFF, zip64_extra("abcd"), true, false});
    CHECK_THROWS_WITH(ZipReader(path), Contains("damaged.zip: entry a: zip64 extra field too short"));
  }
  SECTION("a zip64 size of 2 TiB") {
    std::string size;
    put<uint64_t>(size, uint64_t{1} << 41);
    write("", {0, 0, 0, 0xFFFFFFFF, zip64_extra(size), true, false});
    CHECK_THROWS_WITH(read_entry(path), Contains("damaged.zip: entry a: implausible size 2199023255552"));
  }
  SECTION("4 deflated bytes that claim 10 MB (past deflate's 1032:1)") {
    write("abcd", {8, 0, 4, 10000000, "", true, false});
    CHECK_THROWS_WITH(read_entry(path), Contains("damaged.zip: entry a: 4 deflated bytes cannot inflate to 10000000"));
  }
  SECTION("an end record that defers to a zip64 end record that is not there") {
    write("", {0, 0, 0, 0, "", true, true});
    CHECK_THROWS_WITH(ZipReader(path), Contains("damaged.zip: corrupt zip archive (bad zip64 end record)"));
  }
  SECTION("a local header but an empty directory, given as a PyTorch file") {
    write("", {0, 0, 0, 0, "", false, false});
    CHECK(ZipReader(path).entries().empty());
    CHECK_THROWS_WITH(read_torch_pickle(path), Contains("damaged.zip: an empty zip archive (not a PyTorch file)"));
  }
}

}  // namespace
}  // namespace egom2p
