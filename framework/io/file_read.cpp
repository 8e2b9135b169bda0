#include "framework/io/file_read.h"

#include <fstream>
#include <iterator>

#include "framework/runtime/error.h"

namespace egom2p {

namespace {

bool read_into(const std::filesystem::path& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

}  // namespace

std::string read_file(const std::filesystem::path& path, std::string_view why_expected) {
  std::string data;
  if (!read_into(path, data)) {
    throw IoError(why_expected.empty() ? fmt::format("{}: missing or unreadable", path.string())
                                       : fmt::format("{}: missing or unreadable ({})", path.string(), why_expected));
  }
  return data;
}

std::string read_file_or_empty(const std::filesystem::path& path) {
  std::string data;
  return read_into(path, data) ? data : std::string();
}

}  // namespace egom2p
