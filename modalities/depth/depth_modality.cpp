#include "data/depth_codec.h"
#include "data/video_io.h"
#include "framework/clip_signal.h"
#include "framework/clip_store.h"
#include "framework/error.h"
#include "framework/modality.h"
#include "models/modality_bases.h"

#include <ATen/ATen.h>

namespace egom2p::depth {
namespace {

// The depth modality: inverse depth normalized per clip (DESIGN 4.1), depth.mkv (FFV1 gray16,
// lossless). The signal is x = 2 (v - 1) / 65534 - 1 in [-1, 1]; code 0 is invalid (mask 0).
class DepthModality final : public models::VideoModalityBase {
 public:
  DepthModality() : VideoModalityBase(/*channels=*/1) { set_profile(Profile::kTiny); }
  std::string name() const override { return "depth"; }

  ClipSignal read(const Clip& clip) const override {
    const std::string path = clip.file("depth").string();
    const auto frames = data::read_video(path, data::PixelLayout::kGray16);
    const int64_t n = format_.num_frames, h = format_.height, w = format_.width;
    EGOM2P_CHECK(static_cast<int64_t>(frames.size()) == n, DataError, "{}: {} frames, expected {}",
                 path, frames.size(), n);
    at::Tensor values = at::empty({n, 1, h, w}, at::kFloat);
    at::Tensor valid = at::empty({n, 1, h, w}, at::kBool);
    for (int64_t i = 0; i < n; ++i) {
      const cv::Mat& m = frames[static_cast<size_t>(i)].image;
      EGOM2P_CHECK(m.rows == h && m.cols == w, DataError, "{}: frame {} is {}x{}, expected {}x{}",
                   path, i, m.cols, m.rows, w, h);
      const at::Tensor codes = at::from_blob(m.data, {h, w}, {static_cast<int64_t>(m.step[0]) / 2, 1}, at::kShort)
                                   .to(at::kInt).bitwise_and(0xFFFF);  // uint16 stored as int16
      valid[i][0].copy_(codes.gt(0));
      values[i][0].copy_(codes.sub(1).to(at::kDouble).mul_(2.0 / data::kDepthCodeSpan).sub_(1.0)
                             .clamp_min_(-1.0).mul_(codes.gt(0)).to(at::kFloat));
    }
    return {values, valid};
  }

  void write(ClipWriter& clip, const ClipSignal& signal) const override {
    const int64_t n = format_.num_frames, h = format_.height, w = format_.width;
    const std::string where = clip.final_dir().string();
    EGOM2P_CHECK(signal.values.defined() && signal.values.sizes() == at::IntArrayRef({n, 1, h, w}),
                 DataError, "{}: depth: expected values [{}, 1, {}, {}]", where, n, h, w);
    EGOM2P_CHECK(clip.meta().depth.has_value(), DataError,
                 "{}: depth: set the clip's depth normalization (inv_min, inv_max) before writing", where);
    const at::Tensor values = signal.values.to(at::kDouble).contiguous();
    const at::Tensor valid = signal.valid.defined() ? signal.valid.expand_as(signal.values).to(at::kBool).contiguous()
                                                    : at::ones_like(signal.values, at::kBool);
    auto x = values.accessor<double, 4>();
    auto ok = valid.accessor<bool, 4>();
    std::vector<cv::Mat> frames;
    for (int64_t i = 0; i < n; ++i) {
      cv::Mat codes(static_cast<int>(h), static_cast<int>(w), CV_16UC1);
      for (int64_t r = 0; r < h; ++r)
        for (int64_t c = 0; c < w; ++c)
          codes.at<uint16_t>(static_cast<int>(r), static_cast<int>(c)) =
              ok[i][0][r][c] ? data::code_from_normalized(x[i][0][r][c]) : 0;
      frames.push_back(codes);
    }
    data::VideoEncodeOptions options;
    options.codec = data::VideoEncodeOptions::Codec::kFfv1Gray16;
    options.fps = format_.fps;
    data::write_video(clip.add("depth", "depth.mkv", n, format_.fps).string(), frames, options);
  }
};

}  // namespace
}  // namespace egom2p::depth

EGOM2P_REGISTER_MODALITY(egom2p::depth::DepthModality, "depth", "depth video, 16 frames of per-clip normalized inverse depth");
