#include "app/tokenizer_reconstructions.h"

#include "data/video_io.h"
#include "framework/clip_signal.h"
#include "framework/modality.h"

#include <ATen/ATen.h>
#include <opencv2/core.hpp>

#include <filesystem>

namespace egom2p::app {

std::vector<std::string> write_reconstruction(const Modality& modality, const ClipSignal& input,
                                              const at::Tensor& reconstruction, const std::string& dir) {
  std::filesystem::create_directories(dir);
  const ClipSignal rec{reconstruction.to(at::kFloat).cpu(), input.valid, input.range};
  std::vector<std::string> written = modality.export_files(rec, dir);
  if (modality.kind() != ModalityKind::kVideo) return written;
  const SignalShape shape = modality.signal();
  std::vector<cv::Mat> frames;
  for (int64_t i = 0; i < shape.num_frames; ++i) {
    const double t = static_cast<double>(i) / shape.fps;
    cv::Mat left, right, both;
    modality.render(input, t, left);
    modality.render(rec, t, right);
    cv::hconcat(left, right, both);
    frames.push_back(both);
  }
  data::VideoEncodeOptions v;
  v.fps = shape.fps;
  v.full_chroma = false;  // yuv420p: plays in browsers and every player
  const std::string path = dir + "/side_by_side.mp4";
  data::write_video(path, frames, v);
  written.push_back(path);
  return written;
}

}  // namespace egom2p::app
