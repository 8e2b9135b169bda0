#include "framework/clips/clip_store.h"

#include "framework/config/yaml_file_parser.h"
#include "framework/io/atomic_write.h"
#include "framework/runtime/error.h"
#include "framework/util/text_util.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>

namespace egom2p {
namespace fs = std::filesystem;

bool is_valid_clip_name(const std::string& name) {
  if (name.empty() || name[0] == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

void ClipMeta::validate(const std::string& where) const {
  auto fail = [&](const std::string& key, const std::string& msg) {
    throw DataError(fmt::format("{}: {}: {}", where, key, msg));
  };
  if (version != kClipFormatVersion)
    fail("version", fmt::format("clip format {} is not the {} this build reads{}", version, kClipFormatVersion,
                                version > kClipFormatVersion ? " (written by a newer egom2p)" : ""));
  for (const auto& [key, value] : {std::pair{"dataset", &dataset}, {"split", &split}, {"clip_id", &clip_id}})
    if (!is_valid_clip_name(*value))
      fail(key, fmt::format("'{}' is not a valid name ([A-Za-z0-9_.-], not starting with '.')", *value));
  if (!(duration_s > 0) || !std::isfinite(duration_s)) fail("duration_s", "must be positive");
  if (!std::isfinite(source_start_s)) fail("source.start_s", "must be finite");
  if (modalities.empty()) fail("modalities", "a clip needs at least one modality");
  for (const auto& [name, f] : modalities) {
    const std::string key = "modalities." + name;
    if (f.file.empty() || f.file.find('/') != std::string::npos)
      fail(key + ".file", "must be a file name inside the clip folder");
    if (f.frames <= 0) fail(key + ".frames", "must be positive");
    if (!(f.fps > 0) || !std::isfinite(f.fps)) fail(key + ".fps", "must be positive");
  }
  if (intrinsics) {
    const PinholeIntrinsics& k = *intrinsics;
    if (!(k.fx > 0 && k.fy > 0)) fail("intrinsics", "fx and fy must be positive");
    if (k.width <= 0 || k.height <= 0) fail("intrinsics", "width and height must be positive");
    if (!std::isfinite(k.cx) || !std::isfinite(k.cy)) fail("intrinsics", "cx, cy must be finite");
  }
  for (const auto& [name, values] : params) {
    if (!modalities.count(name)) fail(name, fmt::format("parameters of '{}', which the clip does not have", name));
    for (const auto& [key, value] : values)
      if (!std::isfinite(value)) fail(name + "." + key, "must be finite");
  }
}

double ClipMeta::param(const std::string& modality, const std::string& key, const std::string& where) const {
  auto it = params.find(modality);
  if (it == params.end() || !it->second.count(key))
    throw DataError(fmt::format("{}: meta.yaml: {}.{} missing (the {} file needs it)", where, modality, key, modality));
  return it->second.at(key);
}

ClipMeta read_clip_meta(const fs::path& meta_yaml) {
  const std::string file = meta_yaml.string();
  if (!fs::exists(meta_yaml)) throw DataError(fmt::format("{}: missing (not a complete clip)", file));
  const YamlFileParser p(file, "meta");
  const YAML::Node root = p.load();
  std::vector<std::string> params;
  std::set<std::string> keys{"version", "dataset",    "split",      "clip_id",
                             "source",  "duration_s", "modalities", "intrinsics"};
  for (const auto& kv : root)  // a mapping of its own: a modality's parameters
    if (const std::string key = p.key_name(kv.first, ""); kv.second.IsMap() && !keys.count(key)) params.push_back(key);
  keys.insert(params.begin(), params.end());
  if (const YAML::Node mods = root["modalities"]; mods && mods.IsMap())
    for (const auto& kv : mods) {
      const std::string name = p.key_name(kv.first, "modalities");
      if (root[name] && !root[name].IsMap()) p.fail(root[name], name, "expected a mapping of parameter -> number");
    }
  p.check_keys(root, "", keys);
  ClipMeta m;
  m.version = p.get<int64_t>(root, "version", "version");
  if (m.version != kClipFormatVersion) m.validate(file);  // the version message, before other keys
  m.dataset = p.get<std::string>(root, "dataset", "dataset");
  m.split = p.get<std::string>(root, "split", "split");
  m.clip_id = p.get<std::string>(root, "clip_id", "clip_id");
  m.duration_s = p.get<double>(root, "duration_s", "duration_s");
  if (const YAML::Node source = root["source"]) {
    p.check_keys(source, "source", {"recording", "start_s"});
    m.source_recording = p.get<std::string>(source, "recording", "source.recording");
    m.source_start_s = p.get<double>(source, "start_s", "source.start_s");
  }
  const YAML::Node mods = root["modalities"];
  if (!mods) p.fail(root, "modalities", "missing");
  if (!mods.IsMap()) p.fail(mods, "modalities", "expected a mapping of modality name -> file");
  for (const auto& kv : mods) {
    const std::string name = p.key_name(kv.first, "modalities");
    const std::string key = "modalities." + name;
    p.check_keys(kv.second, key, {"file", "frames", "fps"});
    m.modalities[name] =
        ClipFile{p.get<std::string>(kv.second, "file", key + ".file"),
                 p.get<int64_t>(kv.second, "frames", key + ".frames"), p.get<double>(kv.second, "fps", key + ".fps")};
  }
  if (const YAML::Node k = root["intrinsics"]) {
    p.check_keys(k, "intrinsics", {"model", "fx", "fy", "cx", "cy", "width", "height"});
    const std::string model = p.get<std::string>(k, "model", "intrinsics.model");
    if (model != "pinhole") p.fail(k["model"], "intrinsics.model", "'" + model + "': only 'pinhole' is known");
    m.intrinsics = PinholeIntrinsics{
        p.get<double>(k, "fx", "intrinsics.fx"),        p.get<double>(k, "fy", "intrinsics.fy"),
        p.get<double>(k, "cx", "intrinsics.cx"),        p.get<double>(k, "cy", "intrinsics.cy"),
        p.get<int64_t>(k, "width", "intrinsics.width"), p.get<int64_t>(k, "height", "intrinsics.height")};
  }
  for (const std::string& name : params) {
    const YAML::Node section = root[name];
    for (const auto& kv : section) {
      const std::string key = p.key_name(kv.first, name);
      m.params[name][key] = p.get<double>(section, key, name + "." + key);
    }
  }
  m.validate(file);
  return m;
}

namespace {
// Shortest text that reads back as the same double.
std::string exact(double v) { return fmt::format("{}", v); }
}  // namespace

std::string format_clip_meta(const ClipMeta& m) {
  std::ostringstream out;
  out << "# egom2p standardized clip (docs/data-format.md)\n";
  out << "version: " << m.version << "\n";
  out << "dataset: " << m.dataset << "\nsplit: " << m.split << "\nclip_id: " << m.clip_id << "\n";
  out << "source:\n  recording: \"" << m.source_recording << "\"\n  start_s: " << exact(m.source_start_s) << "\n";
  out << "duration_s: " << exact(m.duration_s) << "\n";
  out << "modalities:\n";
  for (const auto& [name, f] : m.modalities)
    out << "  " << name << ": {file: " << f.file << ", frames: " << f.frames << ", fps: " << exact(f.fps) << "}\n";
  if (m.intrinsics) {
    const PinholeIntrinsics& k = *m.intrinsics;
    out << "intrinsics: {model: pinhole, fx: " << exact(k.fx) << ", fy: " << exact(k.fy) << ", cx: " << exact(k.cx)
        << ", cy: " << exact(k.cy) << ", width: " << k.width << ", height: " << k.height << "}\n";
  }
  for (const auto& [name, values] : m.params) {
    out << name << ": {";
    const char* sep = "";
    for (const auto& [key, value] : values) out << std::exchange(sep, ", ") << key << ": " << exact(value);
    out << "}\n";
  }
  return out.str();
}

Clip Clip::open(const fs::path& dir) {
  Clip clip;
  clip.dir_ = dir;
  clip.meta_ = read_clip_meta(dir / "meta.yaml");
  for (const auto& [name, f] : clip.meta_.modalities)
    if (!fs::exists(dir / f.file))
      throw DataError(
          fmt::format("{}: meta.yaml lists {} for '{}', but the file is missing", dir.string(), f.file, name));
  return clip;
}

const ClipFile& Clip::entry(const std::string& modality) const {
  auto it = meta_.modalities.find(modality);
  if (it == meta_.modalities.end()) {
    std::vector<std::string> present;
    for (const auto& kv : meta_.modalities) present.push_back(kv.first);
    throw DataError(fmt::format("{}: clip has no '{}' (it has: {})", dir_.string(), modality, join(present, ", ")));
  }
  return it->second;
}

fs::path Clip::file(const std::string& modality) const { return dir_ / entry(modality).file; }

ClipWriter::ClipWriter(const fs::path& root, ClipMeta meta) : root_(root), meta_(std::move(meta)) {
  for (const auto& [key, value] :
       {std::pair{"dataset", &meta_.dataset}, {"split", &meta_.split}, {"clip_id", &meta_.clip_id}})
    EGOM2P_CHECK(is_valid_clip_name(*value), DataError, "clip {}: '{}' is not a valid name", key, *value);
  fs::create_directories(final_dir().parent_path());
  dir_ = std::make_unique<AtomicDir>(final_dir());
}

ClipWriter::~ClipWriter() = default;

const fs::path& ClipWriter::dir() const { return dir_->temp_path(); }

fs::path ClipWriter::final_dir() const { return root_ / meta_.dataset / meta_.split / meta_.clip_id; }

fs::path ClipWriter::add(const std::string& modality, const std::string& file, int64_t frames, double fps) {
  meta_.modalities[modality] = ClipFile{file, frames, fps};
  return dir() / file;
}

void ClipWriter::commit() {
  meta_.validate(final_dir().string() + "/meta.yaml");
  for (const auto& [name, f] : meta_.modalities)
    EGOM2P_CHECK(fs::exists(dir() / f.file), DataError, "{}: '{}' declared {} but did not write it",
                 final_dir().string(), name, f.file);
  write_file_atomic(dir() / "meta.yaml", format_clip_meta(meta_));
  dir_->commit();
}

namespace {
std::vector<std::string> subfolders(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_directory() && is_valid_clip_name(name) && name.find(".tmp-") == std::string::npos) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}
}  // namespace

std::vector<std::string> ClipStore::datasets() const { return subfolders(root_); }

std::vector<std::string> ClipStore::splits(const std::string& dataset) const { return subfolders(root_ / dataset); }

std::vector<std::string> ClipStore::clip_ids(const std::string& dataset, const std::string& split) const {
  std::vector<std::string> ids;
  for (const std::string& id : subfolders(root_ / dataset / split))
    if (fs::exists(root_ / dataset / split / id / "meta.yaml")) ids.push_back(id);
  return ids;
}

fs::path ClipStore::clip_dir(const std::string& dataset, const std::string& split, const std::string& clip_id) const {
  return root_ / dataset / split / clip_id;
}

bool ClipStore::contains(const std::string& dataset, const std::string& split, const std::string& clip_id) const {
  return fs::exists(clip_dir(dataset, split, clip_id) / "meta.yaml");
}

Clip ClipStore::open(const std::string& dataset, const std::string& split, const std::string& clip_id) const {
  return Clip::open(clip_dir(dataset, split, clip_id));
}

}  // namespace egom2p
