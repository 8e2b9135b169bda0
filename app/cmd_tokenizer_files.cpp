// `egom2p tokenizer encode | decode --tokenizer DIR --input FILE --out FILE`: one signal file to
// the official token file (.npz, arr_0) and back, as the official tokenization scripts do.
#include <fmt/format.h>

#include <memory>
#include <sstream>

#include "app/cli_common.h"
#include "pipeline/official_tokenizer_run.h"

namespace egom2p::app {
namespace {

struct TokenizerFileOptions {
  std::string tokenizer, input, out, pixels, crop;
  FootageOptions footage;
};

/// "896x504" -> (896, 504); UsageError naming the option otherwise.
std::pair<double, double> parse_size(const std::string& text, const char* option) {
  double w = 0, h = 0;
  char x = 0;
  std::istringstream in(text);
  EGOM2P_CHECK((in >> w >> x >> h) && x == 'x' && w > 0 && h > 0 && in.peek() == EOF, UsageError,
               "{} '{}': expected WIDTHxHEIGHT, e.g. 896x504", option, text);
  return {w, h};
}

void run_encode(const GlobalOptions& global, TokenizerFileOptions o) {
  apply_global_options(global);
  if (!o.pixels.empty()) std::tie(o.footage.pixel_width, o.footage.pixel_height) = parse_size(o.pixels, "--pixels");
  if (!o.crop.empty()) std::tie(o.footage.crop_width, o.footage.crop_height) = parse_size(o.crop, "--crop");
  fmt::print("tokenizer encode: {}\n", encode_file(o.tokenizer, o.input, o.out, o.footage));
}

void run_decode(const GlobalOptions& global, const TokenizerFileOptions& o) {
  apply_global_options(global);
  fmt::print("tokenizer decode: {}\n", decode_file(o.tokenizer, o.input, o.out));
}

}  // namespace

void add_tokenizer_file_commands(CLI::App& tokenizer, GlobalOptions& global) {
  auto e = std::make_shared<TokenizerFileOptions>();
  CLI::App* enc = tokenizer.add_subcommand("encode",
                                           "one signal file -> its tokens as an .npz (arr_0), as the "
                                           "official token files");
  enc->add_option("--tokenizer", e->tokenizer, "tokenizer folder (egom2p import vqvae, tokenizer train)")->required();
  enc->add_option("--input", e->input,
                  "the signal: cam .npy [60, 4, 4] world-from-camera poses or [60, 9] 9-D poses; "
                  "gaze .npy [60, 2] "
                  "points in [0, 1] (or pixels with --pixels); rgb / depth: a video, an image folder or a .npy of "
                  "uint8 frames [T, H, W, 3]; depth also a float array [T, H, W] (.npy, .npz arr_0) of relative depth, "
                  "min-max normalized to 8-bit grey as the official legacy_depth_video_cli.py does (a Cosmos "
                  "tokenizer takes the clip at its own size and length)")
      ->required();
  enc->add_option("--out", e->out, "the token file to write (.npz)")->required();
  enc->add_option("--pixels", e->pixels,
                  "gaze in pixels of an image of this size, WIDTHxHEIGHT (the official example: 896x504)");
  enc->add_option("--crop", e->crop,
                  "with --pixels: the centred crop gaze is normalized to (the official example: 480x480)");
  enc->add_flag("--grey-depth", e->footage.grey_depth,
                "depth: the input is an 8-bit grey video of normalized depth (the official EgoM2P depth videos, "
                "e.g. dep2rgb_holo.mp4), tokenized as the official pipeline does");
  enc->callback([&global, e] { run_encode(global, *e); });
  auto d = std::make_shared<TokenizerFileOptions>();
  CLI::App* dec =
      tokenizer.add_subcommand("decode",
                               "a token file (.npz arr_0 or .npy) -> the decoded signal (.npy "
                               "float32: cam [60, 9] relative to frame 0, gaze [60, 2] in [0, 1]; rgb / depth: "
                               "uint8 frames [T, H, W, 3] as .npy, or a video for another extension)");
  dec->add_option("--tokenizer", d->tokenizer, "tokenizer folder")->required();
  dec->add_option("--input", d->input, "the token file")->required();
  dec->add_option("--out", d->out, "the .npy (or, for video, .mp4) to write")->required();
  dec->callback([&global, d] { run_decode(global, *d); });
}

}  // namespace egom2p::app
