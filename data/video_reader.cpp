// Decoding with libavformat/libavcodec; conversion to RGB8 / GRAY16 with libswscale.
#include "data/libav_util.h"
#include "data/video_io.h"
#include "framework/runtime/error.h"
#include "framework/runtime/log.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

namespace egom2p::data {

struct VideoReader::Impl {
  VideoInfo info;
  PixelLayout layout = PixelLayout::kRgb8;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  SwsContext* sws = nullptr;
  AVPacket* packet = nullptr;
  AVFrame* frame = nullptr;
  int stream_index = -1;
  AVRational time_base{0, 1};
  int64_t first_pts = AV_NOPTS_VALUE;
  int64_t frames_decoded = 0;
  int64_t out_width = 0, out_height = 0;  // 0: the stream's size
  int64_t packets_read = 0;
  double last_t = -std::numeric_limits<double>::infinity();
  bool flushing = false;
  bool finished = false;
  bool index_is_exact = false;  // mp4/mov: the sample table lists every frame

  ~Impl() {
    sws_freeContext(sws);
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&codec);
    avformat_close_input(&format);
  }

  std::string position() const {
    const int64_t byte = format && format->pb ? avio_tell(format->pb) : -1;
    std::string where = frames_decoded == 0 && packets_read > 0 ? fmt::format("at packet {}", packets_read)
                                                                : fmt::format("after frame {}", frames_decoded);
    if (frames_decoded > 0) where += fmt::format(" (t = {:.3f} s)", last_t);
    if (byte >= 0) where += fmt::format(", byte {}", byte);
    return where;
  }

  [[noreturn]] void corrupt(const std::string& what, int err) const {
    throw DataError(fmt::format("{}: corrupt or truncated video: {} {}: {}{}", info.path, what, position(),
                                libav::error_string(err), libav::log_suffix()));
  }

  void open(const std::string& path, int threads) {
    libav::init();
    info.path = path;
    if (!std::filesystem::exists(path)) throw IoError(fmt::format("{}: no such video file", path));
    if (std::filesystem::is_regular_file(path) && std::filesystem::file_size(path) == 0)
      throw DataError(fmt::format("{}: empty file, expected a video", path));
    int err = avformat_open_input(&format, path.c_str(), nullptr, nullptr);
    if (err < 0)
      throw DataError(
          fmt::format("{}: not a readable video: {}{}", path, libav::error_string(err), libav::log_suffix()));
    err = avformat_find_stream_info(format, nullptr);
    if (err < 0)
      throw DataError(
          fmt::format("{}: cannot read stream info: {}{}", path, libav::error_string(err), libav::log_suffix()));
    const AVCodec* decoder = nullptr;
    stream_index = av_find_best_stream(format, AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
    if (stream_index < 0 || !decoder)
      throw DataError(fmt::format("{}: no decodable video stream{}", path,
                                  stream_index == AVERROR_DECODER_NOT_FOUND ? " (unknown codec)" : ""));
    AVStream* stream = format->streams[stream_index];
    time_base = stream->time_base;
    codec = avcodec_alloc_context3(decoder);
    if (!codec) throw IoError(fmt::format("{}: out of memory opening the decoder", path));
    avcodec_parameters_to_context(codec, stream->codecpar);
    codec->thread_count = threads;
    // Report bitstream damage as errors instead of concealing it.
    codec->err_recognition |= AV_EF_EXPLODE;
    err = avcodec_open2(codec, decoder, nullptr);
    if (err < 0)
      throw DataError(fmt::format("{}: cannot open the {} decoder: {}", path, decoder->name, libav::error_string(err)));
    packet = av_packet_alloc();
    frame = av_frame_alloc();
    info.codec = decoder->name;
    info.width = codec->width;
    info.height = codec->height;
    const AVRational rate = stream->avg_frame_rate.num ? stream->avg_frame_rate : stream->r_frame_rate;
    info.header_fps = rate.num && rate.den ? av_q2d(rate) : 0;
    info.header_frames = stream->nb_frames;
    if (stream->duration != AV_NOPTS_VALUE)
      info.header_duration_s = stream->duration * av_q2d(time_base);
    else if (format->duration != AV_NOPTS_VALUE)
      info.header_duration_s = format->duration / double(AV_TIME_BASE);
    const std::string demuxer = format->iformat->name;
    index_is_exact = demuxer.find("mp4") != std::string::npos || demuxer.find("mov") != std::string::npos;
    if (info.width <= 0 || info.height <= 0) throw DataError(fmt::format("{}: video stream has no frame size", path));
  }

  double frame_time(const AVFrame* f) {
    int64_t pts = f->best_effort_timestamp;
    if (pts == AV_NOPTS_VALUE) pts = f->pts;
    if (pts == AV_NOPTS_VALUE) {
      // No timestamps at all: fall back on the nominal rate.
      const double fps = info.header_fps > 0 ? info.header_fps : 30.0;
      return frames_decoded / fps;
    }
    if (first_pts == AV_NOPTS_VALUE) first_pts = pts;
    return (pts - first_pts) * av_q2d(time_base);
  }

  void convert(const AVFrame* f, cv::Mat& out) {
    const AVPixelFormat target = layout == PixelLayout::kRgb8 ? AV_PIX_FMT_RGB24 : AV_PIX_FMT_GRAY16LE;
    const int w = out_width > 0 ? static_cast<int>(out_width) : f->width;
    const int h = out_height > 0 ? static_cast<int>(out_height) : f->height;
    const int flags = (w < f->width || h < f->height) ? SWS_AREA : SWS_BICUBIC;
    sws = sws_getCachedContext(sws, f->width, f->height, static_cast<AVPixelFormat>(f->format), w, h, target, flags,
                               nullptr, nullptr, nullptr);
    if (!sws)
      throw DataError(fmt::format("{}: cannot convert pixel format {} {}", info.path,
                                  av_get_pix_fmt_name(static_cast<AVPixelFormat>(f->format)), position()));
    out.create(h, w, layout == PixelLayout::kRgb8 ? CV_8UC3 : CV_16UC1);
    uint8_t* planes[4] = {out.data, nullptr, nullptr, nullptr};
    int strides[4] = {static_cast<int>(out.step[0]), 0, 0, 0};
    sws_scale(sws, f->data, f->linesize, 0, f->height, planes, strides);
  }

  // Feeds packets until the decoder yields a frame; false at the end.
  bool decode_next(VideoFrame& out, bool want_pixels) {
    while (!finished) {
      int err = avcodec_receive_frame(codec, frame);
      if (err == 0) {
        out.index = frames_decoded;
        out.t = frame_time(frame);
        if (layout != PixelLayout::kNone && want_pixels)
          convert(frame, out.image);
        else
          out.image = cv::Mat();
        av_frame_unref(frame);
        if (out.t <= last_t)
          log::warn("{}: frame {} has time {:.4f} s, not after the previous {:.4f} s", info.path, frames_decoded, out.t,
                    last_t);
        last_t = out.t;
        ++frames_decoded;
        return true;
      }
      if (err == AVERROR_EOF) {
        finished = true;
        break;
      }
      if (err != AVERROR(EAGAIN)) corrupt("decoding failed", err);
      if (flushing) {
        finished = true;
        break;
      }
      err = av_read_frame(format, packet);
      if (err == AVERROR_EOF) {
        flushing = true;
        avcodec_send_packet(codec, nullptr);
        continue;
      }
      if (err < 0) corrupt("reading failed", err);
      if (packet->stream_index != stream_index) {
        av_packet_unref(packet);
        continue;
      }
      ++packets_read;
      if (packet->flags & AV_PKT_FLAG_CORRUPT) {
        av_packet_unref(packet);
        corrupt("damaged packet", AVERROR_INVALIDDATA);
      }
      err = avcodec_send_packet(codec, packet);
      av_packet_unref(packet);
      if (err < 0 && err != AVERROR(EAGAIN)) corrupt("decoding failed", err);
    }
    check_complete();
    return false;
  }

  void check_complete() {
    if (frames_decoded == 0)
      throw DataError(fmt::format("{}: no frame could be decoded{}", info.path, libav::log_suffix()));
    if (info.header_frames > 0 && info.header_frames != frames_decoded) {
      if (index_is_exact && frames_decoded < info.header_frames)
        throw DataError(fmt::format("{}: truncated video: its index lists {} frames, {} decode", info.path,
                                    info.header_frames, frames_decoded));
      log::warn("{}: header says {} frames, {} decode (timestamps are used, not the header)", info.path,
                info.header_frames, frames_decoded);
    }
  }
};

std::vector<double> VideoReader::packet_times() {
  Impl& m = *impl_;
  std::vector<int64_t> pts;
  while (true) {
    const int err = av_read_frame(m.format, m.packet);
    if (err == AVERROR_EOF) break;
    if (err < 0) m.corrupt("reading failed", err);
    const bool mine = m.packet->stream_index == m.stream_index;
    const bool skip = (m.packet->flags & AV_PKT_FLAG_DISCARD) || m.packet->size == 0;
    const int64_t ts = m.packet->pts != AV_NOPTS_VALUE ? m.packet->pts : m.packet->dts;
    const bool corrupt = m.packet->flags & AV_PKT_FLAG_CORRUPT;
    av_packet_unref(m.packet);
    if (!mine || skip) continue;
    ++m.packets_read;
    if (corrupt) m.corrupt("damaged packet", AVERROR_INVALIDDATA);
    if (ts == AV_NOPTS_VALUE) return {};  // no timestamps: the caller decodes instead
    pts.push_back(ts);
  }
  std::sort(pts.begin(), pts.end());
  std::vector<double> times;
  for (int64_t p : pts) times.push_back((p - pts.front()) * av_q2d(m.time_base));
  if (m.index_is_exact && m.info.header_frames > 0 && static_cast<int64_t>(times.size()) < m.info.header_frames)
    throw DataError(fmt::format("{}: truncated video: its index lists {} frames, {} are present", m.info.path,
                                m.info.header_frames, times.size()));
  return times;
}

VideoReader::VideoReader(const std::string& path, PixelLayout layout, int threads) : impl_(std::make_unique<Impl>()) {
  impl_->layout = layout;
  impl_->open(path, threads);
}

VideoReader::~VideoReader() = default;

const VideoInfo& VideoReader::info() const { return impl_->info; }

void VideoReader::set_output_size(int64_t width, int64_t height) {
  EGOM2P_CHECK(width > 0 && height > 0, DataError, "{}: output size {}x{}", impl_->info.path, width, height);
  impl_->out_width = width;
  impl_->out_height = height;
}

bool VideoReader::next(VideoFrame& frame, bool convert) { return impl_->decode_next(frame, convert); }

std::vector<VideoFrame> read_video(const std::string& path, PixelLayout layout) {
  VideoReader reader(path, layout);
  std::vector<VideoFrame> frames;
  VideoFrame frame;
  while (reader.next(frame)) {
    frames.push_back(frame);
    frame.image = cv::Mat();  // next() must not overwrite the stored pixels
  }
  return frames;
}

std::vector<double> read_frame_times(const std::string& path) {
  {
    VideoReader scan(path, PixelLayout::kNone);
    std::vector<double> times = scan.packet_times();
    if (!times.empty()) {
      if (scan.info().header_frames > 0 && scan.info().header_frames != static_cast<int64_t>(times.size()))
        log::warn("{}: header says {} frames, {} decode (timestamps are used, not the header)", path,
                  scan.info().header_frames, times.size());
      return times;
    }
  }
  VideoReader reader(path, PixelLayout::kNone);
  std::vector<double> times;
  VideoFrame frame;
  while (reader.next(frame)) times.push_back(frame.t);
  return times;
}

std::vector<int64_t> nearest_indices(const std::vector<double>& times, const std::vector<double>& targets) {
  EGOM2P_CHECK(!times.empty(), DataError, "nearest_indices: no frame times");
  std::vector<int64_t> out;
  out.reserve(targets.size());
  size_t i = 0;
  for (double target : targets) {
    while (i + 1 < times.size() && times[i + 1] <= target) ++i;
    size_t best = i;
    if (i + 1 < times.size()) {
      const double before = std::abs(times[i] - target), after = std::abs(times[i + 1] - target);
      // Ties (within rounding) go to the even index, as round-half-even gives design.md §4.1's
      // pairing of 8 FPS frame j with 30 FPS sample round(3.75 j): 7.5 -> 8, 22.5 -> 22.
      if (std::abs(after - before) <= 1e-9)
        best = (i % 2 == 0) ? i : i + 1;
      else if (after < before)
        best = i + 1;
    }
    out.push_back(static_cast<int64_t>(best));
  }
  return out;
}

std::vector<cv::Mat> read_frames_at(const std::string& path, PixelLayout layout, const std::vector<int64_t>& indices,
                                    const std::function<cv::Mat(const cv::Mat&)>& transform) {
  std::vector<cv::Mat> out(indices.size());
  if (indices.empty()) return out;
  for (size_t k = 1; k < indices.size(); ++k)
    EGOM2P_CHECK(indices[k] >= indices[k - 1], DataError, "{}: read_frames_at needs ascending indices", path);
  VideoReader reader(path, layout);
  VideoFrame frame;
  size_t k = 0;
  while (k < indices.size() && reader.next(frame)) {
    if (frame.index != indices[k]) continue;
    const cv::Mat result = transform ? transform(frame.image) : frame.image.clone();
    while (k < indices.size() && indices[k] == frame.index) out[k++] = result;
    frame.image = cv::Mat();
  }
  EGOM2P_CHECK(k == indices.size(), DataError, "{}: frame {} requested, the video has {} frames", path,
               indices[k < indices.size() ? k : 0], reader.info().header_frames);
  return out;
}

SelectedFrames select_frames(const std::string& path, PixelLayout layout, const std::vector<double>& targets,
                             double max_error_s, const std::function<cv::Mat(const cv::Mat&)>& transform) {
  for (size_t k = 1; k < targets.size(); ++k)
    EGOM2P_CHECK(targets[k] >= targets[k - 1], DataError, "{}: select_frames needs ascending target times", path);
  // Times from the packets (no decoding), the nearest frame per target by nearest_indices'
  // rule, then one decoding pass that converts only the chosen frames.
  const std::vector<double> times = read_frame_times(path);
  const std::vector<int64_t> indices = nearest_indices(times, targets);
  SelectedFrames out;
  for (size_t j = 0; j < targets.size(); ++j) {
    out.frame_t.push_back(times[static_cast<size_t>(indices[j])]);
    const double error = std::abs(out.frame_t[j] - targets[j]);
    EGOM2P_CHECK(max_error_s <= 0 || error <= max_error_s, DataError,
                 "{}: no frame near t = {:.3f} s (nearest at {:.3f} s, {:.3f} s away; at most {:.3f} "
                 "s allowed): the video is too sparse for the clip frame rate",
                 path, targets[j], out.frame_t[j], error, max_error_s);
  }
  out.images = read_frames_at(path, layout, indices, transform);
  return out;
}

}  // namespace egom2p::data
