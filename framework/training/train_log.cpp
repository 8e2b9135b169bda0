#include "framework/training/train_log.h"

#include "framework/io/tensorboard.h"

#include <fmt/format.h>

#include <sstream>

namespace egom2p {
namespace fs = std::filesystem;

TrainLog::TrainLog(const fs::path& run_dir, bool enabled, bool tensorboard)
    : csv_path_(run_dir / "train_log.csv"), enabled_(enabled) {
  if (!enabled_) return;
  fs::create_directories(run_dir);
  if (tensorboard) tb_ = std::make_unique<TensorBoardWriter>((run_dir / "tensorboard").string());
}

TrainLog::~TrainLog() = default;

void TrainLog::open_csv(const std::map<std::string, double>& first_terms) {
  const bool fresh = !fs::exists(csv_path_) || fs::file_size(csv_path_) == 0;
  if (fresh) {
    for (const auto& [k, v] : first_terms) columns_.push_back(k);
  } else {  // resumed: the columns of the existing header
    std::ifstream in(csv_path_);
    std::string header, cell;
    std::getline(in, header);
    std::stringstream cells(header);
    while (std::getline(cells, cell, ','))
      if (cell != "step" && cell != "lr" && cell != "seconds") columns_.push_back(cell);
  }
  csv_.open(csv_path_, std::ios::app);
  if (fresh) {
    csv_ << "step,lr";
    for (const auto& k : columns_) csv_ << "," << k;
    csv_ << ",seconds\n";
  }
}

void TrainLog::train(int64_t step, const std::map<std::string, double>& terms, double lr, double seconds) {
  if (!enabled_) return;
  if (tb_) {
    tb_->scalar("lr", static_cast<float>(lr), step);
    for (const auto& [k, v] : terms) tb_->scalar("train/" + k, static_cast<float>(v), step);
    tb_->flush();
  }
  if (!csv_.is_open()) open_csv(terms);
  // A fixed set of columns: a term a step lacks (a modality without targets) is left empty.
  csv_ << step << "," << fmt::format("{:.6g}", lr);
  for (const auto& k : columns_) {
    auto it = terms.find(k);
    csv_ << "," << (it == terms.end() ? std::string() : fmt::format("{:.6g}", it->second));
  }
  csv_ << "," << fmt::format("{:.3f}", seconds) << "\n";
  csv_.flush();
}

void TrainLog::validation(int64_t step, const std::map<std::string, double>& metrics) {
  if (!enabled_ || !tb_) return;
  for (const auto& [k, v] : metrics) tb_->scalar("val/" + k, static_cast<float>(v), step);
  tb_->flush();
}

}  // namespace egom2p
