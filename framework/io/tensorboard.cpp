#include "framework/io/tensorboard.h"

#include "framework/runtime/error.h"
#include "framework/util/crc32c.h"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>

namespace egom2p {
namespace {

void varint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7F) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}

template <class T>
void fixed(std::string& out, T v) {  // little-endian, as protobuf's fixed64 / fixed32
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

void bytes_field(std::string& out, int field, const std::string& bytes) {
  varint(out, static_cast<uint64_t>(field) << 3 | 2);  // wire type 2: length-delimited
  varint(out, bytes.size());
  out += bytes;
}

std::string event_header(double wall_time, int64_t step) {
  std::string e;
  varint(e, 1 << 3 | 1);  // wall_time, wire type 1: 64-bit
  fixed(e, wall_time);
  if (step != 0) {
    varint(e, 2 << 3 | 0);  // step, varint
    varint(e, static_cast<uint64_t>(step));
  }
  return e;
}

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

std::string tfrecord(const std::string& data) {
  std::string out, len;
  fixed(len, static_cast<uint64_t>(data.size()));
  out += len;
  fixed(out, mask_crc32c(crc32c(len)));
  out += data;
  fixed(out, mask_crc32c(crc32c(data)));
  return out;
}

std::string event_file_version(double wall_time) {
  std::string e = event_header(wall_time, 0);
  bytes_field(e, 3, "brain.Event:2");
  return e;
}

std::string event_scalar(double wall_time, int64_t step, const std::string& tag, float value) {
  std::string v;
  bytes_field(v, 1, tag);
  varint(v, 2 << 3 | 5);  // simple_value, wire type 5: 32-bit
  fixed(v, value);
  std::string summary;
  bytes_field(summary, 1, v);
  std::string e = event_header(wall_time, step);
  bytes_field(e, 5, summary);
  return e;
}

TensorBoardWriter::TensorBoardWriter(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  EGOM2P_CHECK(!ec, IoError, "{}: cannot create the TensorBoard folder: {}", dir, ec.message());
  char host[256] = "localhost";
  ::gethostname(host, sizeof host - 1);
  const double t = now_seconds();
  path_ = (std::filesystem::path(dir) /
           fmt::format("events.out.tfevents.{}.{}.{}", static_cast<int64_t>(t), host, ::getpid()))
              .string();
  out_.open(path_, std::ios::binary | std::ios::app);
  EGOM2P_CHECK(out_.good(), IoError, "{}: cannot write TensorBoard events", path_);
  const std::string r = tfrecord(event_file_version(t));
  out_.write(r.data(), static_cast<std::streamsize>(r.size()));
}

void TensorBoardWriter::scalar(const std::string& tag, float value, int64_t step) {
  const std::string r = tfrecord(event_scalar(now_seconds(), step, tag, value));
  out_.write(r.data(), static_cast<std::streamsize>(r.size()));
}

void TensorBoardWriter::flush() { out_.flush(); }

}  // namespace egom2p
