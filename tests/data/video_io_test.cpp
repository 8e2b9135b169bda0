#include "data/video_io.h"
#include "framework/runtime/error.h"
#include "tests/test_support.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>

using namespace egom2p;
using namespace egom2p::data;
using Catch::Matchers::Contains;

namespace {

// A moving colour gradient: frames differ, so a wrong frame order or index is visible.
std::vector<cv::Mat> gradient_frames(int n, int w, int h) {
  std::vector<cv::Mat> frames;
  for (int f = 0; f < n; ++f) {
    cv::Mat m(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        m.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>((x * 4 + f * 9) % 256), static_cast<uchar>((y * 4) % 256),
                                          static_cast<uchar>((128 + f * 16) % 256));
    frames.push_back(m);
  }
  return frames;
}

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar s = cv::mean(d);
  return (s[0] + s[1] + s[2]) / 3.0;
}

}  // namespace

TEST_CASE("H.264 write -> read keeps frames within codec tolerance, at 8 FPS", "[unit][video]") {
  test::TempDir dir;
  const std::string path = (dir / "rgb.mp4").string();
  const auto frames = gradient_frames(16, 64, 64);
  write_video(path, frames, {});
  const auto decoded = read_video(path, PixelLayout::kRgb8);
  REQUIRE(decoded.size() == 16);
  for (size_t i = 0; i < decoded.size(); ++i) {
    CHECK(decoded[i].t == Approx(i / 8.0).margin(1e-6));
    CHECK(mean_abs_diff(decoded[i].image, frames[i]) < 1.5);
  }
  // Frame 5 decodes nearest to frame 5, not to a neighbour.
  CHECK(mean_abs_diff(decoded[5].image, frames[5]) < mean_abs_diff(decoded[5].image, frames[6]));
  VideoReader reader(path, PixelLayout::kRgb8);
  CHECK(reader.info().width == 64);
  CHECK(reader.info().header_frames == 16);
  CHECK(reader.info().header_fps == Approx(8.0));
  CHECK_FALSE(std::filesystem::exists(dir / ".rgb.mp4.tmp"));
}

TEST_CASE("FFV1 gray16 write -> read is bit-exact", "[unit][video]") {
  test::TempDir dir;
  const std::string path = (dir / "depth.mkv").string();
  std::vector<cv::Mat> frames;
  cv::RNG rng(7);
  for (int f = 0; f < 16; ++f) {
    cv::Mat m(48, 64, CV_16UC1);
    rng.fill(m, cv::RNG::UNIFORM, 0, 65536);
    frames.push_back(m);
  }
  VideoEncodeOptions options;
  options.codec = VideoEncodeOptions::Codec::kFfv1Gray16;
  write_video(path, frames, options);
  const auto decoded = read_video(path, PixelLayout::kGray16);
  REQUIRE(decoded.size() == 16);
  for (size_t i = 0; i < 16; ++i) {
    REQUIRE(decoded[i].image.type() == CV_16UC1);
    CHECK(cv::countNonZero(decoded[i].image != frames[i]) == 0);
    CHECK(decoded[i].t == Approx(i / 8.0).margin(1e-6));
  }
}

TEST_CASE("select_frames picks the frame nearest each target time in one pass", "[unit][video]") {
  test::TempDir dir;
  const std::string path = (dir / "v30.mp4").string();
  VideoEncodeOptions options;
  options.fps = 30;
  options.preset = "ultrafast";
  write_video(path, gradient_frames(60, 32, 32), options);
  const std::vector<double> targets{0.0, 0.125, 0.25, 0.375, 1.875};
  int transformed = 0;
  const SelectedFrames sel = select_frames(path, PixelLayout::kRgb8, targets, 1.0 / 60 + 1e-6, [&](const cv::Mat& m) {
    ++transformed;
    cv::Mat half;
    cv::resize(m, half, {16, 16});
    return half;
  });
  REQUIRE(sel.images.size() == targets.size());
  // 0.125 s * 30 = frame 3.75 -> 4; 0.375 -> 11.25 -> 11; 1.875 -> 56.25 -> 56.
  CHECK(sel.frame_t[1] == Approx(4 / 30.0));
  CHECK(sel.frame_t[3] == Approx(11 / 30.0));
  CHECK(sel.frame_t[4] == Approx(56 / 30.0));
  CHECK(sel.images[0].cols == 16);
  CHECK(transformed == 5);
  CHECK(nearest_indices({0, 1, 2, 3}, {0.4, 0.5, 1.5, 2.9, 7}) == std::vector<int64_t>{0, 0, 2, 3, 3});
  std::vector<double> t30;
  for (int i = 0; i < 60; ++i) t30.push_back(i / 30.0);
  std::vector<double> t8;
  for (int j = 0; j < 16; ++j) t8.push_back(j / 8.0);
  CHECK(nearest_indices(t30, t8) == std::vector<int64_t>{0, 4, 8, 11, 15, 19, 22, 26, 30, 34, 38, 41, 45, 49, 52, 56});
  // A target far from every frame is an error naming it.
  CHECK_THROWS_WITH(select_frames(path, PixelLayout::kRgb8, {5.0}, 0.05),
                    Contains("t = 5.000 s") && Contains("too sparse"));
}

TEST_CASE("bad video files are clear errors naming the file", "[unit][video]") {
  test::TempDir dir;
  SECTION("missing") { CHECK_THROWS_AS(VideoReader((dir / "none.mp4").string(), PixelLayout::kRgb8), IoError); }
  SECTION("empty") {
    test::write_text(dir / "empty.mp4", "");
    CHECK_THROWS_WITH(VideoReader((dir / "empty.mp4").string(), PixelLayout::kRgb8),
                      Contains("empty.mp4") && Contains("empty file"));
  }
  SECTION("truncated mp4, index at the end (lost)") {
    const std::string path = (dir / "cut.mp4").string();
    VideoEncodeOptions options;
    options.faststart = false;
    write_video(path, gradient_frames(16, 64, 64), options);
    std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
    CHECK_THROWS_AS(read_video(path, PixelLayout::kRgb8), DataError);
    CHECK_THROWS_WITH(read_video(path, PixelLayout::kRgb8), Contains("cut.mp4"));
  }
  SECTION("damage in the middle of an FFV1 file names the position") {
    const std::string path = (dir / "hurt.mkv").string();
    std::vector<cv::Mat> frames(16, cv::Mat(64, 64, CV_16UC1, cv::Scalar(1234)));
    for (int i = 0; i < 16; ++i) frames[i] = cv::Mat(64, 64, CV_16UC1, cv::Scalar(1000 + 100 * i));
    VideoEncodeOptions options;
    options.codec = VideoEncodeOptions::Codec::kFfv1Gray16;
    write_video(path, frames, options);
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    const auto size = static_cast<std::streamoff>(std::filesystem::file_size(path));
    f.seekp(size / 2);
    const std::string noise(64, '\x5a');
    f.write(noise.data(), static_cast<std::streamsize>(noise.size()));
    f.close();
    CHECK_THROWS_WITH(read_video(path, PixelLayout::kGray16),
                      Contains("hurt.mkv") && Contains("corrupt") && Contains("after frame"));
  }
  SECTION("truncated mp4, index first (kept): the missing frames are named") {
    const std::string path = (dir / "cut_fast.mp4").string();
    write_video(path, gradient_frames(16, 64, 64), {});
    std::filesystem::resize_file(path, std::filesystem::file_size(path) * 2 / 3);
    CHECK_THROWS_WITH(read_frame_times(path), Contains("cut_fast.mp4") && Contains("truncated"));
    CHECK_THROWS_WITH(read_video(path, PixelLayout::kRgb8), Contains("cut_fast.mp4"));
  }
  SECTION("garbage") {
    test::write_text(dir / "noise.avi", std::string(4096, 'x'));
    CHECK_THROWS_WITH(read_video((dir / "noise.avi").string(), PixelLayout::kRgb8), Contains("noise.avi"));
  }
  SECTION("odd size for H.264") {
    VideoEncodeOptions options;
    options.full_chroma = false;
    CHECK_THROWS_WITH(VideoWriter((dir / "odd.mp4").string(), 63, 64, options), Contains("even"));
  }
}

TEST_CASE("real file whose header lies: tree.avi says 444 frames, 68 decode", "[unit][video][realdata]") {
  const std::string path = test::realdata("video/opencv_samples_tree.avi");
  if (path.empty()) return;
  VideoReader reader(path, PixelLayout::kRgb8);
  CHECK(reader.info().header_frames == 444);
  CHECK(reader.info().codec == "cinepak");
  const std::vector<double> times = read_frame_times(path);
  REQUIRE(times.size() == 68);
  CHECK(times[1] == Approx(0.733337).margin(1e-4));
  CHECK(times.back() == Approx(29.533481).margin(1e-4));
  for (size_t i = 1; i < times.size(); ++i) CHECK(times[i] > times[i - 1]);
  // Irregular gaps: the nominal 15 FPS would be 0.0667 s apart.
  CHECK(times[1] - times[0] > 0.5);
  // At 8 FPS this video has no frame near most clip times.
  CHECK_THROWS_WITH(select_frames(path, PixelLayout::kRgb8, {0.125, 0.25}, 0.0625), Contains("too sparse"));
}

TEST_CASE("real MJPEG AVI decodes all 16 egocentric frames", "[unit][video][realdata]") {
  const std::string path = test::realdata("video/adl_P11_16frames_mjpeg.avi");
  if (path.empty()) return;
  const auto frames = read_video(path, PixelLayout::kRgb8);
  REQUIRE(frames.size() == 16);
  CHECK(frames[0].image.cols == 342);
  CHECK(frames[15].t == Approx(15 / 30.0).margin(1e-3));
}
