#include "pipeline/demo_report.h"

#include "data/reconstruction.h"
#include "data/report_plots.h"
#include "data/signal_images.h"
#include "data/video_io.h"
#include "framework/clips/clip_store.h"
#include "framework/config/config.h"
#include "framework/io/atomic_write.h"
#include "framework/io/file_read.h"
#include "framework/io/npy_file.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "framework/util/text_util.h"

#include <ATen/ATen.h>
#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <map>
#include <sstream>

namespace egom2p::pipeline {
namespace {
namespace fs = std::filesystem;

std::string read_all(const fs::path& p) { return read_file(p, "its demo stage did not write it"); }

/// A CSV with a header: column name -> values (empty cells NaN).
std::map<std::string, std::vector<double>> read_csv_columns(const fs::path& p, char sep = ',') {
  std::istringstream in(read_all(p));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> names = split_string(line, sep);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto cells = split_string(line, sep);
    for (size_t i = 0; i < names.size(); ++i)
      cols[names[i]].push_back(i < cells.size() && !trim(cells[i]).empty() ? std::stod(cells[i]) : NAN);
  }
  return cols;
}

void write_png(const fs::path& p, const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  write_file_atomic(p, data::png_bytes(bgr));
}

/// The middle frame of a video as a PNG.
void video_still(const fs::path& video, const fs::path& png) {
  const auto frames = data::read_video(video.string(), data::PixelLayout::kRgb8);
  EGOM2P_CHECK(!frames.empty(), DataError, "{}: no frames", video.string());
  write_png(png, frames[frames.size() / 2].image);
}

/// A stream prediction as predict writes it beside its files: <dir>/<target>.npy, the decoded
/// signal [frames, channels]; an undefined signal for a video target, which has none.
ClipSignal predicted_stream(const fs::path& dir, const std::string& target) {
  const fs::path npy = dir / (target + ".npy");
  if (!fs::exists(npy)) return {};
  const at::Tensor values = read_npy(npy.string()).to(at::kFloat);
  return {values, at::ones({values.size(0)}, at::kBool)};
}

/// Per predict task: the target modality's plot of prediction against ground truth (when it
/// draws one) and the middle frame of predict's visualization; the markdown that shows them.
std::string prediction_pictures(const DemoRun& run, const fs::path& pictures) {
  const fs::path out(run.out);
  const Config config = load_config((out / "pretrain" / "config.yaml").string());  // the run's modality settings
  const Clip truth = Clip::open(run.clip);
  std::string md;
  for (const std::string& task : run.predict_tasks) {
    const size_t arrow = task.find("->");
    const std::string condition = task.substr(0, arrow), target = task.substr(arrow + 2);
    const std::string name = condition + "-" + target, title = condition + " -> " + target;
    const fs::path dir = out / "predict" / name;
    const Modality& m = config.modality(target);
    cv::Mat plot;
    const ClipSignal prediction = predicted_stream(dir, target);
    if (prediction.values.defined() && m.report_plot(m.read(truth), prediction, title, plot)) {
      write_png(pictures / (name + "_plot.png"), plot);
      md += fmt::format("![{} against the ground truth](report/{}_plot.png)\n\n", title, name);
    }
    video_still(dir / "visualization.mp4", pictures / (name + ".png"));
    md +=
        fmt::format("- {} (the condition, the prediction): `predict/{}/visualization.mp4`\n\n![{}](report/{}.png)\n\n",
                    title, name, name, name);
  }
  return md;
}

/// `key value` lines of a `tokenizer eval` log (after its "on N clips" line).
std::map<std::string, double> tokenizer_metrics(const fs::path& log) {
  std::istringstream in(read_all(log));
  std::string line;
  std::map<std::string, double> m;
  bool table = false;
  while (std::getline(in, line)) {
    if (line.rfind("tokenizer eval:", 0) == 0) {
      table = true;
      continue;
    }
    if (!table) continue;
    std::istringstream cells(line);
    std::string key;
    double v;
    if (cells >> key >> v) m[key] = v;
  }
  EGOM2P_CHECK(!m.empty(), DataError, "{}: no metrics in the tokenizer eval log", log.string());
  return m;
}

std::string table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::string out = "|";
  for (const auto& h : header) out += " " + h + " |";
  out += "\n|";
  for (size_t i = 0; i < header.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& r : rows) {
    out += "|";
    for (const auto& c : r) out += " " + c + " |";
    out += "\n";
  }
  return out;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

/// Inline markdown of a table cell or paragraph: `code` and ![alt](src) images.
std::string inline_html(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size();) {
    if (s.compare(i, 2, "![") == 0) {
      const size_t close = s.find("](", i), end = close == std::string::npos ? close : s.find(')', close);
      if (end != std::string::npos) {
        out += fmt::format("<img alt=\"{}\" src=\"{}\">", escape(s.substr(i + 2, close - i - 2)),
                           escape(s.substr(close + 2, end - close - 2)));
        i = end + 1;
        continue;
      }
    }
    if (s[i] == '`') {
      const size_t end = s.find('`', i + 1);
      if (end != std::string::npos) {
        out += "<code>" + escape(s.substr(i + 1, end - i - 1)) + "</code>";
        i = end + 1;
        continue;
      }
    }
    out += escape(std::string(1, s[i]));
    ++i;
  }
  return out;
}

}  // namespace

std::string markdown_to_html(const std::string& markdown, const std::string& title) {
  std::istringstream in(markdown);
  std::string line, html = fmt::format(
                        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{}</title><style>"
                        "body{{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}}"
                        "table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:3px 8px}}"
                        "pre{{background:#f4f4f4;padding:8px;overflow-x:auto}}img{{max-width:100%}}"
                        "</style></head><body>\n",
                        escape(title));
  bool in_code = false, in_table = false, in_list = false, header_row = false;
  auto close_blocks = [&] {
    if (in_table) html += "</table>\n";
    if (in_list) html += "</ul>\n";
    in_table = in_list = false;
  };
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) {
      close_blocks();
      html += in_code ? "</pre>\n" : "<pre>";
      in_code = !in_code;
      continue;
    }
    if (in_code) {
      html += escape(line) + "\n";
      continue;
    }
    const std::string t = trim(line);
    if (!t.empty() && t[0] == '|') {
      if (!in_table) {
        close_blocks();
        html += "<table>\n";
        in_table = header_row = true;
      }
      if (t.find("---") != std::string::npos && t.find_first_not_of("|-: ") == std::string::npos) continue;
      auto cells = split_string(t.substr(1, t.size() - (t.back() == '|' ? 2 : 1)), '|');
      html += "<tr>";
      for (const auto& c : cells) html += fmt::format("<{0}>{1}</{0}>", header_row ? "th" : "td", inline_html(trim(c)));
      html += "</tr>\n";
      header_row = false;
      continue;
    }
    if (t.rfind("- ", 0) == 0) {
      if (!in_list) {
        close_blocks();
        html += "<ul>\n";
        in_list = true;
      }
      html += "<li>" + inline_html(t.substr(2)) + "</li>\n";
      continue;
    }
    close_blocks();
    if (t.empty()) continue;
    size_t level = 0;
    while (level < t.size() && t[level] == '#') ++level;
    if (level > 0 && level <= 6 && level < t.size() && t[level] == ' ')
      html += fmt::format("<h{0}>{1}</h{0}>\n", level, inline_html(t.substr(level + 1)));
    else
      html += "<p>" + inline_html(t) + "</p>\n";
  }
  close_blocks();
  if (in_code) html += "</pre>\n";
  return html + "</body></html>\n";
}

std::string write_demo_report(const DemoRun& run) {
  const fs::path out(run.out), pictures = out / "report";
  fs::create_directories(pictures);
  std::string md = "# EgoM2P demo report\n\n";
  md += fmt::format("Everything below was produced by this run of `egom2p demo` in `{}`.\n\n", out.string());

  md += "## Stages\n\n";
  std::vector<std::vector<std::string>> rows;
  double total = 0;
  for (const auto& s : run.stages) {
    rows.push_back({s.name, s.what, s.skipped ? "reused (earlier run)" : "ran", fmt::format("{:.1f}", s.seconds)});
    total += s.seconds;
  }
  rows.push_back({"**total**", "", "", fmt::format("{:.1f}", total)});
  md += table({"stage", "what", "status", "seconds"}, rows) + "\n";

  md += "## Tokenizers: quantization error on the validation clips\n\n";
  {
    std::vector<std::vector<std::string>> trows;
    for (const auto& m : run.modalities) {
      const auto metrics = tokenizer_metrics(out / "logs" / ("tokenizer_eval_" + m + ".log"));
      std::string cells;
      for (const auto& [k, v] : metrics) cells += fmt::format("{}{} {:.4g}", cells.empty() ? "" : ", ", k, v);
      trows.push_back({m, cells});
    }
    md += table({"modality", "metrics"}, trows) + "\n";
  }

  md += "## Pretraining curves\n\n";
  {
    const auto cols = read_csv_columns(out / "pretrain" / "train_log.csv");
    std::vector<data::PlotSeries> series;
    for (const auto& [name, values] : cols)
      if (name.rfind("loss_", 0) == 0)
        series.push_back({name.substr(5), cols.at("step"), values, data::plot_colour(series.size())});
    if (cols.count("loss")) series.push_back({"mean", cols.at("step"), cols.at("loss"), cv::Scalar(0, 0, 0)});
    data::PlotOptions o;
    o.title = "EgoM2P training cross-entropy per modality";
    o.x_label = "step";
    o.y_label = "CE (nats)";
    o.markers = cols.at("step").size() < 30;
    write_png(pictures / "pretrain_loss.png", data::line_plot(series, o));
    md += "![pretraining losses](report/pretrain_loss.png)\n\n";
  }

  md += "## Benchmark tasks against the baselines\n\n";
  {
    std::string eval = read_all(out / "eval" / "eval.md");
    // Its headings one level down, under this section.
    std::string shifted;
    std::istringstream in(eval);
    std::string line;
    while (std::getline(in, line)) shifted += (line.rfind("#", 0) == 0 ? "##" + line : line) + "\n";
    md += shifted + "\n";
  }

  md += "## Predictions on one validation clip\n\n";
  md += fmt::format("Clip `{}`.\n\n", run.clip);
  md += prediction_pictures(run, pictures);

  md += "## 4D reconstruction\n\n";
  {
    const auto points = data::read_ply((out / "reconstruct" / "fused.ply").string());
    write_png(pictures / "point_cloud.png", data::render_point_cloud(points));
    md += fmt::format(
        "Fused cloud of the clip from predicted depth and camera: {} points, `reconstruct/fused.ply` "
        "(MeshLab, Open3D).\n\n![point cloud](report/point_cloud.png)\n\n",
        points.size());
  }

  md += "## Settings\n\n```yaml\n" + run.settings + "```\n";
  const fs::path md_path = out / "report.md";
  write_file_atomic(md_path, md);
  write_file_atomic(out / "report.html", markdown_to_html(md, "EgoM2P demo report"));
  return md_path.string();
}

}  // namespace egom2p::pipeline
