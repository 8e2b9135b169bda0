#pragma once
// The DatasetAdapter interface (DESIGN 3, 4.2): reads one recording folder of a dataset layout
// (generic, tum_rgbd, aria_mps, ...) into time-stamped streams in declared conventions, which
// curation then standardizes into clips. Adapters register by name like modalities.

#include "framework/intrinsics.h"
#include "framework/registry.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace egom2p {

/// Frames on disk (a video file, or one image file per frame) with their times in seconds.
struct FrameStream {
  std::string video_path;                // a container file, or empty when `frame_paths` is used
  std::vector<std::string> frame_paths;  // one image per frame
  std::vector<double> t;                 // seconds, increasing; may be empty for a video file
  double time_offset = 0;                // video file: recording time of its first frame
  double depth_scale = 0;                // depth images only: stored value / depth_scale = metres
};

/// Camera poses already converted to OpenCV axes (x right, y down, z forward), metres.
struct PoseStream {
  std::vector<double> t;
  std::vector<Eigen::Matrix4d> world_from_cam;
};

/// Eye gaze as 2D image points normalized to [0, 1] (x right, y down), with validity.
struct GazeStream {
  std::vector<double> t;
  std::vector<Eigen::Vector2d> point;
  std::vector<bool> valid;
};

/// Everything one recording offers; absent streams are empty optionals. All times are seconds
/// on one clock (the recording's). Gaze points are normalized to the rgb camera's image.
struct Recording {
  std::string id;
  std::string path;
  std::optional<FrameStream> rgb;
  std::optional<FrameStream> depth;
  std::optional<PoseStream> cam;
  std::optional<GazeStream> gaze;
  std::optional<PinholeIntrinsics> intrinsics;  // of the rgb (and registered depth) frames
  bool noisy_depth = false;  // Kinect-style depth: curation fills holes and denoises it
};

class DatasetAdapter {
 public:
  static constexpr const char* kRegistryName = "dataset adapter";
  virtual ~DatasetAdapter() = default;

  /// Recording folders under a dataset root, sorted.
  virtual std::vector<std::string> list_recordings(const std::string& root) const = 0;
  /// Reads one recording; bad or inconsistent files are DataErrors naming file and line.
  virtual Recording read(const std::string& recording_dir) const = 0;
};

using DatasetAdapterRegistry = Registry<DatasetAdapter>;
extern template class Registry<DatasetAdapter>;

}  // namespace egom2p

/// Registers a DatasetAdapter subclass under `name` (the value of `curate.adapter`); the last
/// line of an adapter's .cpp, in-tree or in a plugin.
#define EGOM2P_REGISTER_DATASET_ADAPTER(Class, name, help)                             \
  static const ::egom2p::Registrar<::egom2p::DatasetAdapter> EGOM2P_REGISTRY_CONCAT(   \
      egom2p_adapter_registrar_, __LINE__)(name, help, [] {                            \
    return std::unique_ptr<::egom2p::DatasetAdapter>(std::make_unique<Class>());       \
  })
