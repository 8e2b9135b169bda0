#include "pipeline/panel_video.h"

#include "data/video_io.h"
#include "framework/modality/modality.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace egom2p::pipeline {

void write_panel_video(const std::string& path, const std::vector<Panel>& panels, const Panel* overlay) {
  const SignalShape first = panels.front().first->signal();
  std::vector<cv::Mat> frames;
  for (int64_t i = 0; i < first.num_frames; ++i) {
    const double t = static_cast<double>(i) / first.fps;
    std::vector<cv::Mat> row;
    for (const auto& [mod, sig] : panels) {
      cv::Mat panel;
      mod->render(*sig, t, panel);
      if (!row.empty() && panel.size() != row.front().size()) cv::resize(panel, panel, row.front().size());
      row.push_back(panel);
    }
    if (overlay) overlay->first->render(*overlay->second, t, row.front());
    cv::Mat frame;
    cv::hconcat(row, frame);
    frames.push_back(frame);
  }
  data::VideoEncodeOptions v;
  v.fps = first.fps;
  v.full_chroma = false;  // yuv420p: plays in browsers and every player
  data::write_video(path, frames, v);
}

}  // namespace egom2p::pipeline
