#include "framework/clips/stream_csv.h"

#include "framework/io/atomic_write.h"
#include "framework/runtime/error.h"
#include "framework/util/text_util.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace egom2p {
namespace {
// Shortest text that reads back as the same double; -0 prints as 0.
std::string number(double v) {
  if (std::isnan(v)) return "nan";
  return v == 0 ? "0" : fmt::format("{}", v);
}
}  // namespace

double decimal_of_float(float f) {
  if (!std::isfinite(f)) return static_cast<double>(f);
  return std::strtod(fmt::format("{}", f).c_str(), nullptr);
}

void write_stream_csv(const std::filesystem::path& path, const StreamTable& table) {
  EGOM2P_CHECK(table.rows.size() == table.t.size(), DataError, "{}: {} times for {} rows", path.string(),
               table.t.size(), table.rows.size());
  EGOM2P_CHECK(table.valid.empty() || table.valid.size() == table.t.size(), DataError, "{}: {} valid flags for {} rows",
               path.string(), table.valid.size(), table.t.size());
  std::string text = "t," + join(table.columns, ",") + (table.valid.empty() ? "" : ",valid") + "\n";
  for (size_t i = 0; i < table.rows.size(); ++i) {
    EGOM2P_CHECK(table.rows[i].size() == table.columns.size(), DataError, "{}: row {} has {} values for {} columns",
                 path.string(), i, table.rows[i].size(), table.columns.size());
    text += number(table.t[i]);
    for (double v : table.rows[i]) text += "," + number(v);
    if (!table.valid.empty()) text += table.valid[i] ? ",1" : ",0";
    text += "\n";
  }
  write_file_atomic(path, text);
}

StreamTable read_stream_csv(const std::filesystem::path& path, const std::vector<std::string>& columns, bool with_valid,
                            size_t expected_rows) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw DataError(fmt::format("{}: cannot open", file));
  std::vector<std::string> header{"t"};
  header.insert(header.end(), columns.begin(), columns.end());
  if (with_valid) header.push_back("valid");
  const std::string expected_header = join(header, ",");

  StreamTable table;
  table.columns = columns;
  std::string line;
  int line_no = 0;
  if (!std::getline(in, line)) throw DataError(fmt::format("{}: empty, expected the header {}", file, expected_header));
  ++line_no;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != expected_header)
    throw DataError(fmt::format("{}:1: header '{}', expected '{}'", file, line, expected_header));
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    if (cells.size() != header.size())
      throw DataError(fmt::format("{}:{}: {} cells, expected {} ({})", file, line_no, cells.size(), header.size(),
                                  expected_header));
    std::vector<double> values(cells.size());
    for (size_t j = 0; j < cells.size(); ++j)
      if (!parse_number(cells[j], values[j]))
        throw DataError(fmt::format("{}:{}: column '{}': '{}' is not a number", file, line_no, header[j], cells[j]));
    bool valid = true;
    if (with_valid) {
      const double v = values.back();
      if (v != 0 && v != 1)
        throw DataError(fmt::format("{}:{}: column 'valid': {} is not 0 or 1", file, line_no, cells.back()));
      valid = v == 1;
      table.valid.push_back(valid);
    }
    if (!std::isfinite(values[0])) throw DataError(fmt::format("{}:{}: column 't': not finite", file, line_no));
    if (!table.t.empty() && values[0] <= table.t.back())
      throw DataError(
          fmt::format("{}:{}: t = {} does not increase (previous {})", file, line_no, values[0], table.t.back()));
    for (size_t j = 1; j <= columns.size(); ++j)
      if (!std::isfinite(values[j]) && valid)
        throw DataError(fmt::format("{}:{}: column '{}': {} in a {} row", file, line_no, header[j], cells[j],
                                    with_valid ? "valid" : "(every row must be finite)"));
    table.t.push_back(values[0]);
    table.rows.emplace_back(values.begin() + 1, values.begin() + 1 + static_cast<long>(columns.size()));
  }
  if (expected_rows && table.rows.size() != expected_rows)
    throw DataError(fmt::format("{}: {} rows, expected {}", file, table.rows.size(), expected_rows));
  return table;
}

}  // namespace egom2p
