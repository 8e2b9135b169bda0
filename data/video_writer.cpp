// Encoding with libavcodec (libx264, FFV1) into a container picked from the file extension.
#include "data/libav_util.h"
#include "data/video_io.h"
#include "framework/io/atomic_write.h"
#include "framework/runtime/error.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
#include <cstring>
}

#include <filesystem>
#include <system_error>

namespace egom2p::data {

const char* const kX264Params = "mbtree=0:lookahead-threads=1:sync-lookahead=0";

struct VideoWriter::Impl {
  std::string path;
  std::filesystem::path temp;
  VideoEncodeOptions options;
  int64_t width = 0, height = 0;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  SwsContext* sws = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  int64_t frames = 0;
  AVPixelFormat yuv_format = AV_PIX_FMT_YUV444P;
  bool header_written = false;
  bool finished = false;

  ~Impl() {
    if (format && format->pb) avio_closep(&format->pb);
    avformat_free_context(format);
    avcodec_free_context(&codec);
    sws_freeContext(sws);
    av_frame_free(&frame);
    av_packet_free(&packet);
    if (!finished && !temp.empty()) {
      std::error_code ec;
      std::filesystem::remove(temp, ec);
    }
  }

  [[noreturn]] void fail(const std::string& what, int err) const {
    throw IoError(fmt::format("{}: {}: {}{}", path, what, libav::error_string(err), libav::log_suffix()));
  }

  void open() {
    libav::init();
    const bool h264 = options.codec == VideoEncodeOptions::Codec::kH264;
    EGOM2P_CHECK(width > 0 && height > 0, DataError, "{}: cannot write a {}x{} video", path, width, height);
    EGOM2P_CHECK(!h264 || options.full_chroma || (width % 2 == 0 && height % 2 == 0), DataError,
                 "{}: H.264 (yuv420p) needs an even frame size, got {}x{}", path, width, height);
    EGOM2P_CHECK(options.fps > 0, DataError, "{}: frame rate must be positive", path);
    const AVOutputFormat* container = av_guess_format(nullptr, path.c_str(), nullptr);
    EGOM2P_CHECK(container, DataError, "{}: unknown container extension (use .mp4 or .mkv)", path);
    temp = temporary_sibling(path);
    int err = avformat_alloc_output_context2(&format, container, nullptr, temp.c_str());
    if (err < 0) fail("cannot create the container", err);

    const AVCodec* encoder = h264 ? avcodec_find_encoder_by_name("libx264") : avcodec_find_encoder(AV_CODEC_ID_FFV1);
    if (!encoder && h264) encoder = avcodec_find_encoder(AV_CODEC_ID_H264);
    EGOM2P_CHECK(encoder, IoError, "{}: this FFmpeg has no {} encoder", path, h264 ? "H.264" : "FFV1");
    stream = avformat_new_stream(format, nullptr);
    codec = avcodec_alloc_context3(encoder);
    EGOM2P_CHECK(stream && codec, IoError, "{}: out of memory creating the encoder", path);
    codec->width = static_cast<int>(width);
    codec->height = static_cast<int>(height);
    // 4:4:4 keeps the colour detail of small (64x64) clips that 4:2:0 would halve.
    yuv_format = options.full_chroma ? AV_PIX_FMT_YUV444P : AV_PIX_FMT_YUV420P;
    codec->pix_fmt = h264 ? yuv_format : AV_PIX_FMT_GRAY16LE;
    codec->framerate = av_d2q(options.fps, 100000);
    codec->time_base = av_inv_q(codec->framerate);
    codec->thread_count = options.threads;
    if (h264) {
      av_opt_set(codec->priv_data, "preset", options.preset.c_str(), 0);
      av_opt_set(codec->priv_data, "crf", std::to_string(options.crf).c_str(), 0);
      // Same frames, same bytes (design.md §12 determinism): measured here, x264's macroblock-tree
      // rate control (mbtree) and its lookahead threads give different bits for the same input
      // from one encode to the next within a process; without them output is reproducible.
      av_opt_set(codec->priv_data, "x264-params", kX264Params, 0);
      codec->color_range = AVCOL_RANGE_MPEG;
      codec->colorspace = AVCOL_SPC_BT470BG;  // what swscale's default conversion uses (BT.601)
    } else {
      codec->gop_size = 1;  // FFV1: intra only
      av_opt_set_int(codec->priv_data, "level", 3, 0);
    }
    if (format->oformat->flags & AVFMT_GLOBALHEADER) codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    // Same frames, same bytes: no random container ids, dates or version strings.
    codec->flags |= AV_CODEC_FLAG_BITEXACT;
    format->flags |= AVFMT_FLAG_BITEXACT;
    err = avcodec_open2(codec, encoder, nullptr);
    if (err < 0) fail(fmt::format("cannot open the {} encoder", encoder->name), err);
    avcodec_parameters_from_context(stream->codecpar, codec);
    stream->time_base = codec->time_base;
    stream->avg_frame_rate = codec->framerate;
    err = avio_open(&format->pb, temp.c_str(), AVIO_FLAG_WRITE);
    if (err < 0) fail("cannot open for writing", err);
    AVDictionary* muxer_options = nullptr;
    if (options.faststart && std::string(container->name).find("mp4") != std::string::npos)
      av_dict_set(&muxer_options, "movflags", "+faststart", 0);
    err = avformat_write_header(format, &muxer_options);
    av_dict_free(&muxer_options);
    if (err < 0) fail("cannot write the container header", err);
    header_written = true;

    frame = av_frame_alloc();
    packet = av_packet_alloc();
    frame->format = codec->pix_fmt;
    frame->width = codec->width;
    frame->height = codec->height;
    err = av_frame_get_buffer(frame, 0);
    if (err < 0) fail("cannot allocate a frame", err);
  }

  void drain() {
    while (true) {
      int err = avcodec_receive_packet(codec, packet);
      if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) return;
      if (err < 0) fail("encoding failed", err);
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      err = av_interleaved_write_frame(format, packet);
      if (err < 0) fail("writing failed", err);
    }
  }

  void write(const cv::Mat& image) {
    EGOM2P_CHECK(!finished, DataError, "{}: write() after finish()", path);
    const bool h264 = options.codec == VideoEncodeOptions::Codec::kH264;
    const int expected_type = h264 ? CV_8UC3 : CV_16UC1;
    EGOM2P_CHECK(image.rows == height && image.cols == width && image.type() == expected_type, DataError,
                 "{}: frame {} is {}x{} type {}, expected {}x{} {}", path, frames, image.cols, image.rows, image.type(),
                 width, height, h264 ? "RGB8" : "gray16");
    int err = av_frame_make_writable(frame);
    if (err < 0) fail("frame buffer", err);
    if (h264) {
      sws = sws_getCachedContext(sws, codec->width, codec->height, AV_PIX_FMT_RGB24, codec->width, codec->height,
                                 yuv_format, SWS_BICUBIC | SWS_ACCURATE_RND, nullptr, nullptr, nullptr);
      const uint8_t* planes[4] = {image.data, nullptr, nullptr, nullptr};
      const int strides[4] = {static_cast<int>(image.step[0]), 0, 0, 0};
      sws_scale(sws, planes, strides, 0, codec->height, frame->data, frame->linesize);
    } else {
      for (int r = 0; r < image.rows; ++r)
        std::memcpy(frame->data[0] + r * frame->linesize[0], image.ptr(r), image.cols * 2);
    }
    frame->pts = frames++;
    err = avcodec_send_frame(codec, frame);
    if (err < 0) fail("encoding failed", err);
    drain();
  }

  void finish() {
    if (finished) return;
    EGOM2P_CHECK(frames > 0, DataError, "{}: no frames written", path);
    int err = avcodec_send_frame(codec, nullptr);
    if (err < 0) fail("flushing the encoder", err);
    drain();
    err = av_write_trailer(format);
    if (err < 0) fail("writing the trailer", err);
    avio_closep(&format->pb);
    std::error_code ec;
    std::filesystem::rename(temp, path, ec);
    if (ec) throw IoError(fmt::format("{}: cannot rename {} into place: {}", path, temp.string(), ec.message()));
    finished = true;
  }
};

VideoWriter::VideoWriter(const std::string& path, int64_t width, int64_t height, const VideoEncodeOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->width = width;
  impl_->height = height;
  impl_->options = options;
  impl_->open();
}

VideoWriter::~VideoWriter() = default;

void VideoWriter::write(const cv::Mat& image) { impl_->write(image); }
void VideoWriter::finish() { impl_->finish(); }
int64_t VideoWriter::frames_written() const { return impl_->frames; }

void write_video(const std::string& path, const std::vector<cv::Mat>& frames, const VideoEncodeOptions& options) {
  EGOM2P_CHECK(!frames.empty(), DataError, "{}: no frames to write", path);
  VideoWriter writer(path, frames.front().cols, frames.front().rows, options);
  for (const cv::Mat& f : frames) writer.write(f);
  writer.finish();
}

}  // namespace egom2p::data
