#pragma once
// `egom2p bench curate`: the frames/s of curation's video path (decode, select at 8 FPS,
// resize + crop, encode 2 s clips through a video plugin) and of the `ffmpeg` command-line tool
// doing the same work on the same input, in the same run.

#include "data/curate.h"

#include <string>

namespace egom2p::data {

struct CurateBenchOptions {
  std::string input;     // a video file; empty: a generated 640x480 30 FPS test video
  double seconds = 20;   // length of the generated video
  std::string work_dir;  // scratch folder (removed afterwards)
  int threads = 1;       // codec threads on both sides
  std::string ffmpeg = "ffmpeg";
  int64_t crf = 10;
  std::string preset = "medium";
};

struct CurateBenchResult {
  int64_t source_frames = 0;  // frames the input holds
  int64_t clip_frames = 0;    // frames written (16 per clip)
  int64_t clips = 0;
  double egom2p_s = 0;
  double ffmpeg_s = 0;  // 0 when ffmpeg could not run
  std::string ffmpeg_error;
  double egom2p_fps() const { return egom2p_s > 0 ? source_frames / egom2p_s : 0; }
  double ffmpeg_fps() const { return ffmpeg_s > 0 ? source_frames / ffmpeg_s : 0; }
};

CurateBenchResult bench_curate(const CurateBenchOptions& options, const Modality& video);

}  // namespace egom2p::data
