#include "framework/modality/modality.h"

#include "framework/modality/clip_signal.h"
#include "framework/modality/stream_curator.h"

namespace egom2p {

template class Registry<Modality>;

Profile parse_profile(const std::string& name) {
  if (name == "tiny") return Profile::kTiny;
  if (name == "base") return Profile::kBase;
  throw UsageError(
      fmt::format("unknown profile '{}'{}; expected tiny or base", name, did_you_mean(name, profile_names())));
}

std::string to_string(Profile profile) { return profile == Profile::kTiny ? "tiny" : "base"; }

std::unique_ptr<StreamCurator> Modality::curator(const CurationContext&) const { return nullptr; }

std::vector<std::pair<std::string, ClipSignal>> Modality::baselines(const ClipSignal&) const { return {}; }

std::vector<std::string> Modality::export_files(const ClipSignal&, const std::string&) const { return {}; }

bool Modality::render(const ClipSignal&, double, cv::Mat&) const { return false; }

bool Modality::report_plot(const ClipSignal&, const ClipSignal&, const std::string&, cv::Mat&) const { return false; }

ClipSignal Modality::read_footage(const std::string& path, const FootageOptions&) const {
  throw UsageError(fmt::format("{}: modality '{}' reads no loose footage", path, name()));
}

std::shared_ptr<Tokenizer> Modality::make_tokenizer() const {
  throw UsageError(fmt::format("modality '{}' has no tokenizer", name()));
}

std::string to_string(ModalityKind kind) { return kind == ModalityKind::kVideo ? "video" : "sequence"; }

void VideoFormat::visit(ConfigVisitor& v) {
  v.key("frames", num_frames, "frames per 2 s clip").at_least(1);
  v.key("fps", fps, "video frame rate after curation").positive();
  v.key("height", height, "pixels, after resize and centre crop").at_least(1);
  v.key("width", width, "pixels, after resize and centre crop").at_least(1);
}

void StreamFormat::visit(ConfigVisitor& v) {
  v.key("frames", num_frames, "samples per 2 s clip").at_least(1);
  v.key("fps", fps, "stream rate after resampling").positive();
}

int64_t TokenLayout::num_tokens() const {
  int64_t n = grid.empty() ? 0 : 1;
  for (int64_t g : grid) n *= g;
  return n;
}

std::string TokenLayout::grid_string() const {
  std::string s;
  for (size_t i = 0; i < grid.size(); ++i) s += (i ? "x" : "") + std::to_string(grid[i]);
  return s;
}

}  // namespace egom2p
