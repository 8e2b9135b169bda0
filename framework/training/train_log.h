#pragma once
// The trainer's logs: train_log.csv (step, lr, the loss terms, seconds since the start) with
// columns fixed by its header (a resumed run appends under the existing one), and optionally
// TensorBoard scalars (train/*, val/*, lr).

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace egom2p {

class TensorBoardWriter;

class TrainLog {
 public:
  /// Writes under `run_dir` (train_log.csv, tensorboard/); nothing when `enabled` is false (the
  /// ranks other than the main one).
  TrainLog(const std::filesystem::path& run_dir, bool enabled, bool tensorboard);
  ~TrainLog();
  void train(int64_t step, const std::map<std::string, double>& terms, double lr, double seconds);
  void validation(int64_t step, const std::map<std::string, double>& metrics);

 private:
  void open_csv(const std::map<std::string, double>& first_terms);
  std::filesystem::path csv_path_;
  bool enabled_;
  std::ofstream csv_;
  std::vector<std::string> columns_;  // of the CSV, fixed by its header
  std::unique_ptr<TensorBoardWriter> tb_;
};

}  // namespace egom2p
