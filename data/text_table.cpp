#include "data/text_table.h"

#include "framework/runtime/error.h"
#include "framework/util/text_util.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>

namespace egom2p::data {
namespace {

std::vector<std::string> split(const std::string& line, char delimiter) {
  std::vector<std::string> cells;
  if (delimiter == ' ') {
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i >= line.size()) break;
      size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
      cells.push_back(line.substr(i, j - i));
      i = j;
    }
    return cells;
  }
  size_t start = 0;
  while (true) {
    const size_t end = line.find(delimiter, start);
    cells.push_back(trim(line.substr(start, end - start)));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return cells;
}

}  // namespace

size_t TextTable::column_index(const std::string& name) const {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  throw DataError(fmt::format("{}: missing column '{}'{}; the header has: {}", path, name, did_you_mean(name, columns),
                              join(columns, ", ")));
}

std::vector<double> TextTable::column(const std::string& name) const {
  const size_t j = column_index(name);
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(r[j]);
  return out;
}

TextTable read_text_table(const std::string& path, const TextTableOptions& options) {
  std::ifstream in(path);
  if (!in) throw IoError(fmt::format("{}: cannot open", path));
  TextTable table;
  table.path = path;
  char delimiter = options.delimiter;
  std::string raw;
  int64_t line_no = 0;
  bool header_pending = options.has_header;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string line = trim(raw);
    if (line.empty() || line[0] == options.comment) continue;
    if (delimiter == 0) delimiter = line.find(',') != std::string::npos ? ',' : ' ';
    std::vector<std::string> cells = split(line, delimiter);
    if (header_pending) {
      table.columns = cells;
      header_pending = false;
      continue;
    }
    const size_t expected = !table.columns.empty() ? table.columns.size() : static_cast<size_t>(options.min_columns);
    if (cells.size() < expected)
      throw DataError(fmt::format("{}:{}: {} cells, expected {}{}", path, line_no, cells.size(), expected,
                                  table.columns.empty() ? "" : " (one per header column)"));
    if (!table.columns.empty() && cells.size() > table.columns.size())
      throw DataError(fmt::format("{}:{}: {} cells, but the header names {} columns", path, line_no, cells.size(),
                                  table.columns.size()));
    std::vector<double> row(cells.size());
    for (size_t j = 0; j < cells.size(); ++j) {
      if (parse_number(cells[j], row[j])) continue;
      if (options.allow_text) {
        row[j] = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      const std::string col = j < table.columns.size() ? " ('" + table.columns[j] + "')" : "";
      throw DataError(fmt::format("{}:{}: column {}{}: '{}' is not a number", path, line_no, j + 1, col, cells[j]));
    }
    table.rows.push_back(std::move(row));
    table.lines.push_back(line_no);
  }
  if (in.bad()) throw IoError(fmt::format("{}: read error", path));
  if (header_pending) throw DataError(fmt::format("{}: empty file, expected a header line and rows", path));
  return table;
}

}  // namespace egom2p::data
