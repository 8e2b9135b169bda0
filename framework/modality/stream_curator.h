#pragma once
// A modality's share of curation (Modality::curator): it reads the recording stream of its name
// and writes the modality's file of each clip window. Curation plans the clips over the span all
// curators share and asks each for every clip; the modality alone knows its stream's format.

#include "framework/modality/intrinsics.h"
#include "framework/modality/recording.h"
#include "framework/runtime/error.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace egom2p {

class ClipWriter;

/// What a curator may use besides its own modality's config.
struct CurationContext {
  const Recording& recording;
  double max_frame_error_s = 0.0625;  // |source frame time - clip frame time| a video accepts
};

/// A clip window the stream cannot fill (a hole, too sparse frames, no valid pixel): the
/// modality is left out of that clip, which is still written with the others.
struct WindowUnusable : DataError {
  using DataError::DataError;
};

class StreamCurator {
 public:
  virtual ~StreamCurator() = default;
  /// Sample (frame) times, seconds on the recording's clock: clips lie inside the span that
  /// every curator of the recording covers.
  virtual std::vector<double> times() const = 0;
  /// Before the first clip: the start times of the clips that will be written, so that a video
  /// decodes only the frames they use.
  virtual void prepare(const std::vector<double>& clip_starts) {}
  /// Writes the modality's file of the clip starting at `start` into `clip`. `camera` is the
  /// curator of the recording's camera stream (nullptr: none), for streams in its image
  /// coordinates. WindowUnusable leaves the modality out of this clip; other errors fail the
  /// recording.
  virtual void write_clip(double start, const StreamCurator* camera, ClipWriter& clip) = 0;

  /// A video curator's resize + centre crop of its recording image onto the clip frames: true
  /// for those, which then map normalized points and intrinsics with the two below.
  virtual bool maps_image() const { return false; }
  virtual Eigen::Vector2d clip_point(const Eigen::Vector2d& normalized) const { return normalized; }
  /// The clip frames' intrinsics from the recording's (given for their own image size).
  virtual PinholeIntrinsics clip_intrinsics(const PinholeIntrinsics& recording) const { return recording; }
};

}  // namespace egom2p
