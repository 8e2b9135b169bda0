#pragma once
// Video files through FFmpeg (libavformat/libavcodec/libswscale): decoding any container and
// codec FFmpeg reads into frames with timestamps, and the two encodings of the clip format
// (design.md §4.1): high-quality H.264 for RGB and lossless FFV1 gray16le for depth.
// Headers stay free of libav*; frames are OpenCV matrices.

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace egom2p::data {

/// What a container says about its first video stream. The header's frame count and rate are
/// hints only (real files lie: count frames by decoding).
struct VideoInfo {
  std::string path;
  std::string codec;
  int64_t width = 0, height = 0;
  double header_fps = 0;      // 0 when the container gives none
  int64_t header_frames = 0;  // 0 when the container gives none
  double header_duration_s = 0;
};

/// Pixel layout of decoded frames: 8-bit RGB (CV_8UC3, R first), 16-bit gray (CV_16UC1), or
/// none (timestamps only: frames are decoded but not converted).
enum class PixelLayout { kRgb8, kGray16, kNone };

struct VideoFrame {
  int64_t index = 0;  // 0-based position in decoding order
  double t = 0;       // seconds from the stream's first frame (presentation time)
  cv::Mat image;
};

/// Sequential decoder of a file's first video stream. Corrupt or truncated data is a DataError
/// naming the file and the position (frame index, time, byte offset); never a crash.
class VideoReader {
 public:
  VideoReader(const std::string& path, PixelLayout layout, int threads = 1);
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  const VideoInfo& info() const;
  /// Frames come out resized to width x height (area averaging when shrinking) in the same
  /// conversion that changes their pixel format: cheaper than converting, then resizing.
  void set_output_size(int64_t width, int64_t height);
  /// Decodes the next frame; false at the end of the stream. With convert == false the frame is
  /// decoded (time and index set) but its pixels are not converted (frame.image left empty).
  bool next(VideoFrame& frame, bool convert = true);
  /// Presentation times of every frame from the packets alone (no decoding), in the time base
  /// of next(); empty when the container gives packets without timestamps. Reads the whole
  /// file: call it on a reader that is not used for next().
  std::vector<double> packet_times();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Every frame of a file (small files, tests).
std::vector<VideoFrame> read_video(const std::string& path, PixelLayout layout);

/// Timestamps of every frame, from packet timestamps when the container has them (fast: no
/// decoding), else by decoding. Header frame counts are never trusted.
std::vector<double> read_frame_times(const std::string& path);

/// For each target time (ascending), the index into `times` (ascending) of the nearest one;
/// ties go to the even index (round half to even: 8 FPS clip frame j of a 30 FPS source is
/// round(3.75 j) = 0, 4, 8, 11, 15, 19, 22, ... as design.md §4.1 lists).
std::vector<int64_t> nearest_indices(const std::vector<double>& times, const std::vector<double>& targets);

/// Frame-accurate selection by time with one decoding pass: for each target time (ascending,
/// seconds on the stream's clock) the frame nearest to it, passed through `transform` (e.g. a
/// resize) as soon as it is chosen so that only the selected, transformed frames are kept.
/// `max_error_s` > 0 bounds |frame time - target|: DataError naming the target otherwise.
struct SelectedFrames {
  std::vector<cv::Mat> images;  // one per target
  std::vector<double> frame_t;  // time of the chosen frame, per target
};
SelectedFrames select_frames(const std::string& path, PixelLayout layout, const std::vector<double>& targets,
                             double max_error_s, const std::function<cv::Mat(const cv::Mat&)>& transform = {});

/// Encoder settings. H.264 (libx264, yuv444p by default) for RGB; FFV1 gray16le (lossless) for depth.
struct VideoEncodeOptions {
  enum class Codec { kH264, kFfv1Gray16 };
  Codec codec = Codec::kH264;
  double fps = 8;
  int64_t crf = 10;               // H.264 quality: 0 lossless .. 51; 10 is visually lossless
  std::string preset = "medium";  // x264 speed/size trade-off
  bool full_chroma = true;        // H.264: yuv444p (High 4:4:4); false: yuv420p for old players
  bool faststart = true;          // .mp4: index (moov) before the data, readable while streaming
  int threads = 1;
};

/// x264 settings every H.264 file gets (reproducible bytes); the ffmpeg reference in
/// `bench curate` uses them too.
extern const char* const kX264Params;

/// Writes frames of one size into a container chosen by the file extension (.mp4, .mkv, ...).
/// The file appears at `path` only after finish() (temporary name + rename).
class VideoWriter {
 public:
  VideoWriter(const std::string& path, int64_t width, int64_t height, const VideoEncodeOptions& options);
  ~VideoWriter();  // without finish(): the temporary is removed
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// RGB8 (CV_8UC3) for H.264, CV_16UC1 for FFV1; DataError on a wrong size or type.
  void write(const cv::Mat& image);
  void finish();
  int64_t frames_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The frames at `indices` (ascending decoding positions, repeats allowed) in one decoding pass,
/// each passed through `transform` once; DataError when the file has fewer frames.
std::vector<cv::Mat> read_frames_at(const std::string& path, PixelLayout layout, const std::vector<int64_t>& indices,
                                    const std::function<cv::Mat(const cv::Mat&)>& transform = {});

/// Convenience: a whole clip at once.
void write_video(const std::string& path, const std::vector<cv::Mat>& frames, const VideoEncodeOptions& options);

}  // namespace egom2p::data
