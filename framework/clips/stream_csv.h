#pragma once
// The stream files of a clip (gaze.csv, cam.csv, a plugin's <name>.csv; design.md §4.1): a header
// `t,<columns>[,valid]` and one row per sample. Written with shortest round-trip numbers, so
// write -> read is exact.

#include <filesystem>
#include <string>
#include <vector>

namespace egom2p {

struct StreamTable {
  std::vector<std::string> columns;       // value columns, without t and valid
  std::vector<double> t;                  // seconds from the clip start
  std::vector<std::vector<double>> rows;  // rows[i].size() == columns.size(); NaN allowed
  std::vector<bool> valid;                // empty when the file has no valid column
};

/// The double nearest the shortest decimal that reads back as `f` ("0.1" for 0.1f), so that
/// float tensors give short CSV text and still read back as the same floats.
double decimal_of_float(float f);

/// Writes atomically. DataError when a row has the wrong width.
void write_stream_csv(const std::filesystem::path& path, const StreamTable& table);

/// Reads a stream file whose header must be exactly t,<columns>[,valid] (with_valid) and which
/// must have `expected_rows` rows (0: any). Errors name file:line and the column; t must
/// increase; NaN is accepted only where with_valid and valid == 0.
StreamTable read_stream_csv(const std::filesystem::path& path, const std::vector<std::string>& columns, bool with_valid,
                            size_t expected_rows);

}  // namespace egom2p
