#pragma once
// The Modality plugin interface (design.md §3) and the plain descriptions it gives of its signal
// and token layout. Clip I/O, tokenizers and metrics join this interface in later issues; each
// is a virtual method here, so nothing outside a plugin branches on which modality it is.

#include "framework/config/config_visitor.h"
#include "framework/plugins/registry.h"

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace at {
class Tensor;
}
namespace cv {
class Mat;
}

namespace egom2p {
class Tokenizer;  // framework/modality/tokenizer.h

class Clip;
class ClipWriter;
struct ClipSignal;    // framework/modality/clip_signal.h
class StreamCurator;  // framework/modality/stream_curator.h
struct CurationContext;

/// Size presets (design.md §1.1): tiny runs on 2 CPU cores, base is the paper's.
enum class Profile { kTiny, kBase };
Profile parse_profile(const std::string& name);  // "tiny" | "base"; UsageError otherwise
std::string to_string(Profile profile);
inline const std::vector<std::string>& profile_names() {
  static const std::vector<std::string> names{"tiny", "base"};
  return names;
}

enum class ModalityKind { kVideo, kSequence };
std::string to_string(ModalityKind kind);

/// The standardized signal of one clip (design.md §4.1): frames x channels [x height x width].
struct SignalShape {
  int64_t num_frames = 0;
  double fps = 0;
  int64_t channels = 0;
  int64_t height = 0;  // video only; 0 for sequences
  int64_t width = 0;
};

/// Timing and size of a video modality's clip; keys `frames`, `fps`, `height`, `width`.
struct VideoFormat {
  int64_t num_frames = 16;  // frames per 2 s clip
  double fps = 8;
  int64_t height = 256;  // pixels after resize + centre crop
  int64_t width = 256;
  void visit(ConfigVisitor& v);
};

/// Timing of a stream modality's clip; keys `frames`, `fps`.
struct StreamFormat {
  int64_t num_frames = 60;  // samples per 2 s clip
  double fps = 30;
  void visit(ConfigVisitor& v);
};

/// The discrete tokens of one clip: a grid of token positions, each one of codebook_size codes.
struct TokenLayout {
  std::vector<int64_t> grid;  // {t, h, w} for video, {n} for sequences
  int64_t codebook_size = 0;
  int64_t num_tokens() const;
  std::string grid_string() const;  // "5x32x32"
};

/// Networks a modality's learned metrics run on: metric name ("fvd") -> TorchScript file.
using MetricNetworks = std::map<std::string, std::string>;

/// How loose real footage is read (Modality::read_footage).
struct FootageOptions {
  double depth_scale = 1000;  // stored depth value per metre (1000: mm, 5000: TUM)
  double min_depth_m = 0.05, max_depth_m = 20;
  // A stream in pixels of a source image (gaze): that image's width and height, and the centred
  // crop the coordinates are normalized to (0: the whole image). 0 x 0: already in [0, 1].
  double pixel_width = 0, pixel_height = 0, crop_width = 0, crop_height = 0;
  // Depth footage that is already an 8-bit grey video of normalized depth (the official EgoM2P
  // depth videos): its grey level is the signal, as the official pipeline hands it to Cosmos.
  bool grey_depth = false;
};

/// A modality plugin. One instance per run; its config is the `modalities.<name>` section,
/// with defaults set by the profile.
class Modality {
 public:
  static constexpr const char* kRegistryName = "modality";
  virtual ~Modality() = default;

  /// Short [a-z0-9_] name, as registered ("rgb").
  virtual std::string name() const = 0;
  virtual ModalityKind kind() const = 0;
  /// Resets the config to the profile's defaults (before the config file is read).
  virtual void set_profile(Profile profile) = 0;
  /// Declares the config keys of `modalities.<name>`.
  virtual void visit_config(ConfigVisitor& v) = 0;
  /// The standardized clip signal under the current config.
  virtual SignalShape signal() const = 0;
  /// The token grid and codebook size under the current config.
  virtual TokenLayout layout() const = 0;
  /// Fixed sin-cos positional embedding of the token grid: [num_tokens, dim] float.
  virtual at::Tensor posemb(int64_t dim) const = 0;

  /// The clip's standardized signal (shape signal()) and validity; DataError naming the file
  /// when the clip's file is malformed or of another shape.
  virtual ClipSignal read(const Clip& clip) const = 0;
  /// Writes `signal` (shape signal()) as this modality's file of a clip under construction.
  virtual void write(ClipWriter& clip, const ClipSignal& signal) const = 0;

  /// Curation: what this modality reads of a recording (the stream of its name) and how it
  /// standardizes a clip window of it into its clip file; nullptr when the recording has no
  /// such stream (the default: the modality is never curated). DataError naming the recording
  /// when the stream is of another kind or malformed.
  virtual std::unique_ptr<StreamCurator> curator(const CurationContext& context) const;

  /// Benchmark metrics of predicted against ground-truth signals ([N, ...signal] each; the
  /// ground truth's validity applies), averaged over the N clips: name -> value. The default
  /// has none.
  virtual std::map<std::string, double> metrics(const ClipSignal& prediction, const ClipSignal& ground_truth) const {
    return {};
  }

  /// The metrics this modality computes with a network the user supplies (rgb: fvd, lpips);
  /// the default has none.
  virtual std::vector<std::string> metric_networks() const { return {}; }
  /// Those metrics of predicted against ground-truth signals, for the networks given (names
  /// of metric_networks(); the others are not computed).
  virtual std::map<std::string, double> network_metrics(const ClipSignal& prediction, const ClipSignal& ground_truth,
                                                        const MetricNetworks& networks) const {
    return {};
  }

  /// The naive predictions a benchmark reports beside a model (design.md §11), for the N clips of
  /// `ground_truth` ([N, ...signal]): name -> prediction of the same shape. Each may use what a
  /// trivial method would know (a clip's own mean, the image centre). The default has none.
  virtual std::vector<std::pair<std::string, ClipSignal>> baselines(const ClipSignal& ground_truth) const;

  /// Writes one clip's signal (shape signal(); a prediction) as the files users open elsewhere
  /// (a TUM trajectory for evo, a CSV, 16-bit frames, an mp4) into `dir`, each atomically;
  /// returns their paths. The default writes none.
  virtual std::vector<std::string> export_files(const ClipSignal& signal, const std::string& dir) const;

  /// Draws one clip's signal at time t (s from the clip start) for a visualization. A video
  /// modality replaces `canvas` by its frame as RGB8 (a panel); a stream modality draws onto the
  /// RGB8 `canvas` it is given (a gaze dot, a trajectory inset). False when it draws nothing
  /// (the default).
  virtual bool render(const ClipSignal& signal, double t, cv::Mat& canvas) const;

  /// A report's picture of one clip's prediction against its ground truth (signals of shape
  /// signal(); `task` names it, "rgb -> cam"): a plot as RGB8 into `image` (a top-down trajectory,
  /// gaze over time). False when the modality draws none (the default; its video panels show it).
  virtual bool report_plot(const ClipSignal& truth, const ClipSignal& prediction, const std::string& task,
                           cv::Mat& image) const;

  /// A clip signal (shape signal()) from loose real footage: a video file, an image folder or
  /// one image, centre-cropped and resized like curation, `frames` evenly spaced picks (a still
  /// clip from one image). For checks on real frames outside any recording layout. The default:
  /// UsageError, the modality reads none.
  virtual ClipSignal read_footage(const std::string& path, const FootageOptions& options) const;

  /// A new, untrained tokenizer of this modality under the current config (the caller loads
  /// weights or trains it). The default: UsageError, the modality has none.
  virtual std::shared_ptr<Tokenizer> make_tokenizer() const;

  /// Lets a Modality be a config section (ConfigVisitor::section calls s.visit(v)).
  void visit(ConfigVisitor& v) { visit_config(v); }
};

using ModalityRegistry = Registry<Modality>;
extern template class Registry<Modality>;

}  // namespace egom2p

/// Registers a Modality subclass; the last line of a plugin's .cpp.
#define EGOM2P_REGISTER_MODALITY(Class, name, help)                                                                  \
  static const ::egom2p::Registrar<::egom2p::Modality> EGOM2P_REGISTRY_CONCAT(egom2p_modality_registrar_, __LINE__)( \
      name, help, [] { return std::unique_ptr<::egom2p::Modality>(std::make_unique<Class>()); })
