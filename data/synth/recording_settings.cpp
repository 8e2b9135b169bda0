#include "data/synth/recording_settings.h"

#include "framework/runtime/error.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

namespace egom2p::data::synth {

std::vector<RecordingSetting> recording_settings(const Job& job, const SynthConfig& c) {
  const Variant& v = job.variant;
  auto flag = [](bool b) { return std::string(b ? "true" : "false"); };
  return {{"seed", fmt::format("{}", job.seed)},
          {"seconds", fmt::format("{}", v.seconds)},
          {"rgb", flag(v.rgb)},
          {"depth", flag(v.depth)},
          {"gaze", flag(v.gaze)},
          {"cam", flag(v.cam)},
          {"noisy_depth", flag(v.noisy_depth)},
          {"width", fmt::format("{}", c.width)},
          {"height", fmt::format("{}", c.height)},
          {"fps", fmt::format("{}", c.fps)},
          {"hfov_deg", fmt::format("{}", c.hfov_deg)},
          {"crf", fmt::format("{}", c.crf)},
          {"salient_scale", fmt::format("{}", job.salient_scale)},
          {"warmup_s", fmt::format("{}", c.warmup_s), "0"},
          {"handling", fmt::format("{}", c.handling), "0"},
          {"depth_min_m", fmt::format("{}", c.depth_min_m), "0"}};
}

std::string settings_line(const Job& job, const SynthConfig& config) {
  std::string line = "settings: {";
  const auto settings = recording_settings(job, config);
  for (size_t i = 0; i < settings.size(); ++i)
    line += fmt::format("{}{}: {}", i ? ", " : "", settings[i].key, settings[i].value);
  return line + "}\n";
}

bool recording_matches(const std::filesystem::path& dir, const Job& job, const SynthConfig& config) {
  const std::filesystem::path file = dir / "synth.yaml";
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw IoError(fmt::format("{}: cannot read the finished recording's settings: {}", file.string(), e.what()));
  }
  const YAML::Node written = root["settings"];
  if (!written || !written.IsMap()) return false;
  for (const RecordingSetting& s : recording_settings(job, config)) {
    const YAML::Node was_node = written[s.key];
    const std::string was =
        was_node ? was_node.as<std::string>() : (s.absent_means.empty() ? std::string("(missing)") : s.absent_means);
    if (was != s.value)
      throw UsageError(fmt::format(
          "{}: this finished recording has {} {}, the config asks for {}; synth.resume keeps finished recordings, so "
          "write to a new --out, or --set synth.resume=false to render them again",
          file.string(), s.key, was, s.value));
  }
  return true;
}

}  // namespace egom2p::data::synth
