// TensorBoard event files: golden bytes of the TFRecord framing and the Event protos. The golden
// records were computed independently of this code (bitwise CRC-32C, struct packing by hand).
#include "framework/io/tensorboard.h"
#include "framework/util/crc32c.h"
#include "tests/test_support.h"

#include <cstring>
#include <fstream>
#include <iterator>

using namespace egom2p;

namespace {
std::string hex(const std::string& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : bytes) {
    out.push_back(digits[c >> 4]);
    out.push_back(digits[c & 15]);
  }
  return out;
}
}  // namespace

TEST_CASE("tensorboard: scalar and file-version records match golden bytes", "[unit][tensorboard]") {
  // u64 length 23 | masked crc32c of it | Event{wall_time 1.5, step 3, summary{value{tag "a",
  // simple_value 2.0}}} | masked crc32c of the event.
  CHECK(hex(tfrecord(event_scalar(1.5, 3, "a", 2.0f))) ==
        "1700000000000000e7cef81e09000000000000f83f10032a0a0a080a01611500000040e81c3a9d");
  CHECK(hex(tfrecord(event_file_version(1.5))) ==
        "1800000000000000a37f4b2209000000000000f83f1a0d627261696e2e4576656e743a322a28646c");
  CHECK(crc32c(std::string_view("123456789")) == 0xE3069283u);
}

TEST_CASE("tensorboard: the writer starts with the file version and appends framed scalars", "[unit][tensorboard]") {
  test::TempDir dir;
  std::string path;
  {
    TensorBoardWriter w((dir / "tb").string());
    w.scalar("train/loss", 0.5f, 10);
    w.flush();
    path = w.path();
  }
  CHECK(path.find("events.out.tfevents.") != std::string::npos);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes(std::istreambuf_iterator<char>(in), {});
  // Two records: each is 8 + 4 + length + 4 bytes; the second's payload is the scalar event.
  uint64_t len0 = 0;
  std::memcpy(&len0, bytes.data(), 8);
  REQUIRE(bytes.size() > 16 + len0);
  const std::string second = bytes.substr(16 + len0);
  uint64_t len1 = 0;
  std::memcpy(&len1, second.data(), 8);
  CHECK(second.size() == 16 + len1);
  CHECK(second.find("train/loss") != std::string::npos);
  uint32_t crc = 0;
  std::memcpy(&crc, second.data() + 12 + len1, 4);
  CHECK(crc == mask_crc32c(crc32c(second.data() + 12, len1)));
}
