#pragma once
// The standardized clip on disk (docs/data-format.md): <root>/<dataset>/<split>/<clip_id>/ holding
// meta.yaml and one file per present modality. Clips are written under a temporary name and
// renamed when complete, so a clip folder with a meta.yaml is always whole.

#include "framework/modality/intrinsics.h"

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace egom2p {

class AtomicDir;

/// meta.yaml `version` this build writes and reads.
inline constexpr int64_t kClipFormatVersion = 1;

/// One modality's file in a clip.
struct ClipFile {
  std::string file;  // name inside the clip folder ("rgb.mp4")
  int64_t frames = 0;
  double fps = 0;
};

struct ClipMeta {
  int64_t version = kClipFormatVersion;
  std::string dataset, split, clip_id;
  std::string source_recording;  // the recording the clip was cut from
  double source_start_s = 0;     // clip t = 0 in the recording's time
  double duration_s = 2.0;
  std::map<std::string, ClipFile> modalities;   // present modalities only
  std::optional<PinholeIntrinsics> intrinsics;  // after resize/crop; required with video
  /// Per modality, the numbers its file needs besides itself (depth: the inverse-depth range
  /// its codes span), written as a top-level section named after the modality; each modality
  /// checks its own.
  std::map<std::string, std::map<std::string, double>> params;

  /// params[modality][key]; DataError naming `where` (a clip) when it is missing.
  double param(const std::string& modality, const std::string& key, const std::string& where) const;

  /// DataError naming `where` (a meta.yaml path) and the field on any inconsistency.
  void validate(const std::string& where) const;
};

/// Reads and validates a meta.yaml; errors name file:line and the key.
ClipMeta read_clip_meta(const std::filesystem::path& meta_yaml);
/// The YAML text of a clip's meta.yaml.
std::string format_clip_meta(const ClipMeta& meta);

/// A complete clip folder opened for reading.
class Clip {
 public:
  /// DataError when the folder has no valid meta.yaml or a listed file is missing.
  static Clip open(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  const ClipMeta& meta() const { return meta_; }
  bool has(const std::string& modality) const { return meta_.modalities.count(modality) > 0; }
  /// Path of a modality's file; DataError naming the clip when the modality is absent.
  std::filesystem::path file(const std::string& modality) const;
  const ClipFile& entry(const std::string& modality) const;

 private:
  std::filesystem::path dir_;
  ClipMeta meta_;
};

/// A clip under construction: files go into dir(), commit() validates, writes meta.yaml and
/// renames the folder into place (replacing an older clip of the same id).
class ClipWriter {
 public:
  ClipWriter(const std::filesystem::path& root, ClipMeta meta);
  ~ClipWriter();
  ClipWriter(const ClipWriter&) = delete;
  ClipWriter& operator=(const ClipWriter&) = delete;

  /// The temporary folder the modality files are written into.
  const std::filesystem::path& dir() const;
  ClipMeta& meta() { return meta_; }
  const ClipMeta& meta() const { return meta_; }
  /// Declares a modality's file and returns where to write it.
  std::filesystem::path add(const std::string& modality, const std::string& file, int64_t frames, double fps);
  /// Final folder of the clip.
  std::filesystem::path final_dir() const;
  void commit();

 private:
  std::filesystem::path root_;
  ClipMeta meta_;
  std::unique_ptr<AtomicDir> dir_;
};

/// A root of clips: <root>/<dataset>/<split>/<clip_id>/meta.yaml.
class ClipStore {
 public:
  explicit ClipStore(std::filesystem::path root) : root_(std::move(root)) {}
  const std::filesystem::path& root() const { return root_; }

  std::vector<std::string> datasets() const;
  std::vector<std::string> splits(const std::string& dataset) const;
  /// Complete clips (with meta.yaml) of one split, sorted; temporaries are skipped.
  std::vector<std::string> clip_ids(const std::string& dataset, const std::string& split) const;
  std::filesystem::path clip_dir(const std::string& dataset, const std::string& split,
                                 const std::string& clip_id) const;
  bool contains(const std::string& dataset, const std::string& split, const std::string& clip_id) const;
  Clip open(const std::string& dataset, const std::string& split, const std::string& clip_id) const;

 private:
  std::filesystem::path root_;
};

/// Whether a name may be a dataset, split or clip id: [A-Za-z0-9_.-]+, not starting with '.'.
bool is_valid_clip_name(const std::string& name);

}  // namespace egom2p
