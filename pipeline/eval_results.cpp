#include "pipeline/eval_benchmark.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace egom2p::pipeline {

std::map<std::string, std::map<std::string, PairedDifference>> paired_against_first(const EvalTaskResult& r) {
  std::map<std::string, std::map<std::string, PairedDifference>> out;
  if (r.rows.empty()) return out;
  const auto& first = r.rows.front().per_clip;
  for (size_t i = 1; i < r.rows.size(); ++i)
    for (const auto& [k, values] : r.rows[i].per_clip) {
      const auto it = first.find(k);
      if (it != first.end() && it->second.size() == values.size() && !values.empty())
        out[r.rows[i].method][k] = paired_difference(it->second, values);
    }
  return out;
}

namespace {
std::vector<std::string> metric_columns(const EvalTaskResult& r) {
  std::vector<std::string> cols;
  for (const auto& row : r.rows)
    for (const auto& [k, v] : row.metrics)
      if (std::find(cols.begin(), cols.end(), k) == cols.end()) cols.push_back(k);
  return cols;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (static_cast<unsigned char>(ch) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<int>(ch));
      continue;
    }
    out += ch;
  }
  return out + "\"";
}

std::string json_number(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "null"; }
}  // namespace

std::string format_eval_tables(const std::vector<EvalTaskResult>& results) {
  std::string out;
  for (const auto& r : results) {
    const auto cols = metric_columns(r);
    out += fmt::format("### {} ({} clips)\n\n| method |", r.task.name, r.clips);
    for (const auto& k : cols) out += " " + k + " |";
    out += " s / clip |\n|---|";
    for (size_t i = 0; i <= cols.size(); ++i) out += "---:|";
    out += "\n";
    for (const auto& row : r.rows) {
      out += "| " + row.method + " |";
      for (const auto& k : cols) {
        auto it = row.metrics.find(k);
        out += it == row.metrics.end() ? " - |" : fmt::format(" {:.4g} |", it->second);
      }
      out += row.seconds_per_clip < 0 ? " - |\n" : fmt::format(" {:.3f} |\n", row.seconds_per_clip);
    }
    out += "\n";
    // Whether the differences to the first row are more than the spread between clips.
    const auto paired = paired_against_first(r);
    if (paired.empty()) continue;
    std::vector<std::string> keys;
    for (const auto& k : cols)
      for (const auto& [method, diffs] : paired)
        if (diffs.count(k) && std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
    out += fmt::format(
        "Paired with {} on the same clips: the mean of (row - it) per clip, +- a 95 % interval; "
        "`*` where the interval excludes 0.\n\n| method |",
        r.rows.front().method);
    for (const auto& k : keys) out += " " + k + " |";
    out += "\n|---|";
    for (size_t i = 0; i < keys.size(); ++i) out += "---:|";
    out += "\n";
    for (const auto& row : r.rows) {
      const auto it = paired.find(row.method);
      if (it == paired.end()) continue;
      out += "| " + row.method + " |";
      for (const auto& k : keys) {
        const auto d = it->second.find(k);
        out += d == it->second.end() ? " - |"
                                     : fmt::format(" {:+.4g} +- {:.2g}{} |", d->second.mean, d->second.half_width,
                                                   d->second.significant() ? " *" : "");
      }
      out += "\n";
    }
    out += "\n";
  }
  return out;
}

std::string eval_results_json(const std::vector<EvalTaskResult>& results, const EvalConfig& c, uint64_t seed) {
  std::string out = fmt::format(
      "{{\n  \"checkpoint\": {},\n  \"split\": {},\n  \"decoding\": {{\"steps\": {}, \"schedule\": {}, \"cfg\": {}, "
      "\"temperature\": {}, \"top_p\": {}, \"top_k\": {}, "
      "\"sequence_samples\": {}, \"video_samples\": {}, \"sample_temperature\": {}, \"via_samples\": {}, "
      "\"precision\": {}, \"sampling\": {}, \"seed\": {}}},\n  \"tasks\": [",
      json_string(c.checkpoint), json_string(c.split), c.steps, json_string(c.schedule), json_number(c.cfg),
      json_number(c.temperature), json_number(c.top_p), c.top_k, c.sequence_samples, c.video_samples,
      json_number(c.sample_temperature), c.via_samples, json_string(c.precision), json_string(c.sampling), seed);
  for (size_t t = 0; t < results.size(); ++t) {
    const auto& r = results[t];
    const auto paired = paired_against_first(r);
    out += fmt::format("{}\n    {{\"task\": {}, \"clip_store\": {}, \"clips\": {}, \"rows\": [", t ? "," : "",
                       json_string(r.task.name), json_string(r.clip_store), r.clips);
    for (size_t i = 0; i < r.rows.size(); ++i) {
      const auto& row = r.rows[i];
      out +=
          fmt::format("{}\n      {{\"method\": {}, \"seconds_per_clip\": {}, \"metrics\": {{", i ? "," : "",
                      json_string(row.method), row.seconds_per_clip < 0 ? "null" : json_number(row.seconds_per_clip));
      bool first = true;
      for (const auto& [k, v] : row.metrics) {
        out += fmt::format("{}{}: {}", first ? "" : ", ", json_string(k), json_number(v));
        first = false;
      }
      out += "}";
      if (const auto p = paired.find(row.method); p != paired.end()) {
        out += ", \"minus_first\": {";
        first = true;
        for (const auto& [k, d] : p->second) {
          out += fmt::format("{}{}: {{\"mean\": {}, \"ci95\": {}}}", first ? "" : ", ", json_string(k),
                             json_number(d.mean), json_number(d.half_width));
          first = false;
        }
        out += "}";
      }
      out += "}";
    }
    out += "\n    ]}";
  }
  return out + "\n  ]\n}\n";
}

std::string eval_results_csv(const std::vector<EvalTaskResult>& results) {
  std::string out = "task,clips,method,metric,value\n";
  auto cell = [](const std::string& s) { return s.find(',') == std::string::npos ? s : "\"" + s + "\""; };
  for (const auto& r : results) {
    const auto paired = paired_against_first(r);
    for (const auto& row : r.rows) {
      for (const auto& [k, v] : row.metrics)
        out += fmt::format("{},{},{},{},{:.6g}\n", r.task.name, r.clips, cell(row.method), k, v);
      if (const auto p = paired.find(row.method); p != paired.end())
        for (const auto& [k, d] : p->second)
          out += fmt::format("{0},{1},{2},{3}_minus_first,{4:.6g}\n{0},{1},{2},{3}_minus_first_ci95,{5:.6g}\n",
                             r.task.name, r.clips, cell(row.method), k, d.mean, d.half_width);
      if (row.seconds_per_clip >= 0)
        out += fmt::format("{},{},{},seconds_per_clip,{:.6g}\n", r.task.name, r.clips, cell(row.method),
                           row.seconds_per_clip);
    }
  }
  return out;
}

}  // namespace egom2p::pipeline
