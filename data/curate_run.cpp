#include "data/curate_run.h"

#include "framework/clips/clip_store.h"
#include "framework/io/atomic_write.h"
#include "framework/io/folder_lock.h"
#include "framework/runtime/error.h"
#include "framework/runtime/log.h"
#include "framework/runtime/parallel.h"
#include "framework/runtime/progress_bar.h"

#include <c10/util/Exception.h>
#include <opencv2/core.hpp>

#include <filesystem>
#include <mutex>

namespace egom2p::data {
namespace fs = std::filesystem;

namespace {
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}
}  // namespace

std::string format_curate_summary(const CurateConfig& config, const CurateSummary& s) {
  std::map<std::string, int64_t> per_split, per_modality;
  for (const auto& r : s.recordings) {
    per_split[r.split] += r.clips_written + r.clips_existing;
    for (const auto& [m, n] : r.modalities_written) per_modality[m] += n;
  }
  std::string out = "# egom2p curate summary\n";
  out += fmt::format("dataset: {}\nadapter: {}\ninput: {}\n", config.dataset, config.adapter, quoted(config.input));
  out += fmt::format("recordings: {}\nrecordings_failed: {}\nclips_written: {}\nclips_existing: {}\n",
                     s.recordings.size(), s.failed, s.clips_written, s.clips_existing);
  out += "clips_per_split:";
  for (const auto& [k, v] : per_split) out += fmt::format("\n  {}: {}", k, v);
  out += per_split.empty() ? " {}\n" : "\n";
  out += "modalities_written:";
  for (const auto& [k, v] : per_modality) out += fmt::format("\n  {}: {}", k, v);
  out += per_modality.empty() ? " {}\n" : "\n";
  out += "per_recording:\n";
  for (const auto& r : s.recordings) {
    out += fmt::format("  - recording: {}\n    split: {}\n    clips_written: {}\n    clips_existing: {}\n",
                       quoted(r.recording), r.split, r.clips_written, r.clips_existing);
    if (r.windows_empty) out += fmt::format("    windows_without_usable_data: {}\n", r.windows_empty);
    if (!r.modalities_dropped.empty()) {
      std::vector<std::string> items;
      for (const auto& [m, n] : r.modalities_dropped) items.push_back(fmt::format("{}: {}", m, n));
      out += fmt::format("    clips_missing_a_modality: {{{}}}\n", fmt::join(items, ", "));
    }
    if (r.failed()) out += fmt::format("    error: {}\n", quoted(r.error));
    if (!r.notes.empty()) {
      out += "    notes:\n";
      for (const auto& n : r.notes) out += fmt::format("      - {}\n", quoted(n));
    }
  }
  return out;
}

CurateSummary curate_dataset(const CurateConfig& config, const std::vector<const Modality*>& modalities,
                             const CurateRunOptions& options) {
  EGOM2P_CHECK(!config.input.empty(), UsageError, "curate.input: no dataset folder given (--set curate.input=DIR)");
  const auto adapter = DatasetAdapterRegistry::global().create(config.adapter);
  const std::vector<std::string> dirs = adapter->list_recordings(config.input);
  EGOM2P_CHECK(!dirs.empty(), DataError, "{}: no {} recordings found", config.input, config.adapter);
  const FolderLock lock(options.out_root, "curate");  // once the input is known good: no empty folder otherwise

  CurateSummary summary;
  summary.dataset = config.dataset;
  summary.recordings.resize(dirs.size());
  // Adapters name a recording by its folder, so the splits are known before anything is read.
  std::vector<std::string> ids;
  for (const std::string& d : dirs) ids.push_back(fs::path(d).filename().string());
  const std::vector<std::string> splits = assign_splits(ids, config, options.seed);
  const int64_t workers = std::max<int64_t>(1, std::min<int64_t>(options.workers, static_cast<int64_t>(dirs.size())));
  if (workers > 1) cv::setNumThreads(1);  // parallel over recordings, not inside OpenCV calls

  ProgressBarOptions bar_options;
  bar_options.label = "curate " + config.dataset;
  bar_options.unit = "recordings";
  std::unique_ptr<ProgressBar> bar;
  if (options.progress) bar = std::make_unique<ProgressBar>(static_cast<int64_t>(dirs.size()), bar_options);
  std::mutex mutex;
  int64_t clips_so_far = 0;
  std::exception_ptr fail_fast_error;
  try {
    parallel_for(dirs.size(), workers, [&](size_t i) {
      RecordingReport report;
      report.recording = fs::path(dirs[i]).filename().string();
      std::exception_ptr error;  // egom2p errors are rethrown as they are (their exit code)
      try {
        const Recording rec = adapter->read(dirs[i]);
        report = curate_recording(rec, options.out_root, splits[i], config, modalities);
      } catch (const Error& e) {
        report.error = e.what();
        error = std::current_exception();
      } catch (const cv::Exception& e) {
        report.error = fmt::format("{}: OpenCV: {}", dirs[i], e.what());
      } catch (const c10::Error& e) {
        report.error = fmt::format("{}: {}", dirs[i], e.what_without_backtrace());
      }
      const std::string message = report.error;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (report.failed()) log::warn("curate: {} skipped: {}", report.recording, report.error);
        clips_so_far += report.clips_written + report.clips_existing;
        summary.recordings[i] = std::move(report);
        if (bar) bar->advance(1, fmt::format("{} clips", clips_so_far));
      }
      if (!message.empty() && options.fail_fast)
        std::rethrow_exception(error ? error : std::make_exception_ptr(DataError(message)));
    });
  } catch (...) {
    fail_fast_error = std::current_exception();  // the summary is written first
  }
  if (bar) bar->finish();

  // Recordings never started (fail-fast) are left out of the summary.
  summary.recordings.erase(std::remove_if(summary.recordings.begin(), summary.recordings.end(),
                                          [](const RecordingReport& r) { return r.recording.empty(); }),
                           summary.recordings.end());
  for (const auto& r : summary.recordings) {
    summary.clips_written += r.clips_written;
    summary.clips_existing += r.clips_existing;
    summary.failed += r.failed() ? 1 : 0;
  }
  const fs::path dataset_dir = fs::path(options.out_root) / config.dataset;
  fs::create_directories(dataset_dir);
  summary.summary_path = (dataset_dir / "curate_summary.yaml").string();
  write_file_atomic(summary.summary_path, format_curate_summary(config, summary));
  if (fail_fast_error) std::rethrow_exception(fail_fast_error);
  return summary;
}

std::vector<CurateSummary> curate_all(const CurateConfig& config, const std::vector<const Modality*>& modalities,
                                      const CurateRunOptions& options) {
  if (!config.input_holds_datasets) return {curate_dataset(config, modalities, options)};
  EGOM2P_CHECK(fs::is_directory(config.input), IoError, "{}: no such folder of datasets", config.input);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(config.input))
    if (e.is_directory() && is_valid_clip_name(e.path().filename().string()))
      names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EGOM2P_CHECK(!names.empty(), DataError, "{}: no dataset folders", config.input);
  std::vector<CurateSummary> out;
  for (const std::string& name : names) {
    CurateConfig one = config;
    one.input_holds_datasets = false;
    one.dataset = name;
    one.input = (fs::path(config.input) / name).string();
    out.push_back(curate_dataset(one, modalities, options));
  }
  return out;
}

}  // namespace egom2p::data
