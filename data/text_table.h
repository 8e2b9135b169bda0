#pragma once
// Numeric text tables (CSV or whitespace separated): trajectories (TUM, EuRoC, Aria MPS),
// gaze and timestamp files. Every error names the file, the line and the column.

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p::data {

struct TextTableOptions {
  bool has_header = true;   // first non-comment line names the columns
  char comment = '#';       // lines starting with it (after spaces) are skipped
  char delimiter = 0;       // 0: ',' when the first data line has one, else whitespace
  int64_t min_columns = 0;  // rows with fewer cells are errors
  bool allow_text = false;  // keep non-numeric cells as NaN instead of failing (e.g. uids)
};

struct TextTable {
  std::string path;
  std::vector<std::string> columns;       // header names; empty without a header
  std::vector<std::vector<double>> rows;  // rows[i][j]; NaN cells allowed ("nan")
  std::vector<int64_t> lines;             // 1-based source line of each row

  int64_t num_rows() const { return static_cast<int64_t>(rows.size()); }
  /// Index of a named column; DataError listing the header when absent.
  size_t column_index(const std::string& name) const;
  /// All values of one column.
  std::vector<double> column(const std::string& name) const;
};

TextTable read_text_table(const std::string& path, const TextTableOptions& options = {});

}  // namespace egom2p::data
