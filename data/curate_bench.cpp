#include "data/curate_bench.h"

#include "data/video_io.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"

#include <opencv2/imgproc.hpp>

#include <sys/wait.h>
#include <chrono>
#include <cstdio>
#include <filesystem>

namespace egom2p::data {
namespace fs = std::filesystem;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A textured, moving test picture (codecs must work for it, unlike a flat colour).
void generate_video(const std::string& path, double seconds, int threads) {
  VideoEncodeOptions o;
  o.fps = 30;
  o.crf = 18;
  o.preset = "veryfast";
  o.threads = threads;
  VideoWriter writer(path, 640, 480, o);
  cv::Mat frame(480, 640, CV_8UC3);
  const int n = static_cast<int>(seconds * 30);
  for (int i = 0; i < n; ++i) {
    for (int y = 0; y < 480; ++y)
      for (int x = 0; x < 640; ++x)
        frame.at<cv::Vec3b>(y, x) =
            cv::Vec3b(static_cast<uchar>((x + 2 * i) ^ y), static_cast<uchar>(y + i), static_cast<uchar>((x * y) >> 8));
    cv::circle(frame, {320 + static_cast<int>(200 * std::sin(i * 0.05)), 240}, 40, {255, 255, 255}, -1);
    writer.write(frame);
  }
  writer.finish();
}

// Runs a command; returns its exit status and its last output line.
int run(const std::string& command, std::string& output) {
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe)) output = buffer;
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

CurateBenchResult bench_curate(const CurateBenchOptions& options, const Modality& video) {
  const SignalShape format = video.signal();
  EGOM2P_CHECK(!options.work_dir.empty(), UsageError, "bench curate: no work folder");
  const fs::path work(options.work_dir);
  fs::create_directories(work);
  std::string input = options.input;
  if (input.empty()) {
    input = (work / "source.mp4").string();
    generate_video(input, options.seconds, options.threads);
  }
  CurateBenchResult result;

  // egom2p: the curation path itself, on a generic recording holding only this video.
  const fs::path rec_dir = work / "recording";
  fs::create_directories(rec_dir);
  Recording rec;
  rec.id = "bench";
  rec.path = rec_dir.string();
  FrameStream stream;
  stream.video_path = input;
  rec.streams[video.name()] = stream;
  rec.camera = video.name();
  CurateConfig config;
  config.dataset = "bench";
  config.resume = false;
  config.max_frame_error_s = 1.0;  // any input frame rate
  const auto t0 = std::chrono::steady_clock::now();
  const RecordingReport report = curate_recording(rec, (work / "clips").string(), "train", config, {&video});
  result.egom2p_s = seconds_since(t0);
  EGOM2P_CHECK(!report.failed(), DataError, "bench curate: {}", report.error);
  result.clips = report.clips_written;
  result.clip_frames = report.clips_written * format.num_frames;
  result.source_frames = static_cast<int64_t>(read_frame_times(input).size());

  // ffmpeg: decode, 8 FPS, scale to cover + centre crop, the same H.264 settings, and a keyframe
  // every clip length (each clip file starts with one).
  const std::string filter =
      fmt::format("fps={},scale={}:{}:force_original_aspect_ratio=increase:flags=area,crop={}:{}", format.fps,
                  format.width, format.height, format.width, format.height);
  const std::string command = fmt::format(
      "{} -nostdin -hide_banner -loglevel error -y -threads {} -i {} -vf {} -frames:v {} -c:v libx264 -preset {} "
      "-crf {} -g {} -x264-params {} -pix_fmt yuv444p -threads {} {}",
      options.ffmpeg, options.threads, shell_quote(input), shell_quote(filter), result.clip_frames, options.preset,
      options.crf, format.num_frames, kX264Params, options.threads, shell_quote((work / "ffmpeg_out.mp4").string()));
  std::string output;
  const auto t1 = std::chrono::steady_clock::now();
  const int status = run(command, output);
  result.ffmpeg_s = seconds_since(t1);
  if (status != 0) {
    result.ffmpeg_s = 0;
    result.ffmpeg_error = fmt::format("`{}` exited {}: {}", options.ffmpeg, status, output);
  }
  std::error_code ec;
  fs::remove_all(work, ec);
  return result;
}

}  // namespace egom2p::data
