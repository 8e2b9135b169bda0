#pragma once
// Reading a whole small file (an index, a log, a record) into memory: one place for the open
// check and its message, so every reader names the file the same way.

#include <filesystem>
#include <string>
#include <string_view>

namespace egom2p {

/// The file's bytes. IoError "<path>: missing or unreadable" (and ` (<why_expected>)` when given,
/// e.g. "its demo stage did not write it") when it cannot be opened.
std::string read_file(const std::filesystem::path& path, std::string_view why_expected = {});

/// The file's bytes, or "" when it is absent or unreadable: for records that may not exist yet.
std::string read_file_or_empty(const std::filesystem::path& path);

}  // namespace egom2p
