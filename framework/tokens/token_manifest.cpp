#include "framework/tokens/token_manifest.h"
#include "framework/tokens/token_store.h"

#include "framework/config/yaml_file_parser.h"
#include "framework/io/atomic_write.h"
#include "framework/io/file_read.h"
#include "framework/io/mapped_file.h"
#include "framework/runtime/error.h"
#include "framework/tokens/token_format.h"
#include "framework/util/crc32c.h"
#include "framework/util/text_util.h"

#include <ATen/ATen.h>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

namespace egom2p {
namespace fs = std::filesystem;
using namespace token_format;

const TokenSplitInfo* TokenDatasetInfo::split(const std::string& name) const {
  for (const auto& s : splits)
    if (s.name == name) return &s;
  return nullptr;
}

int64_t TokenManifest::modality_index(const std::string& name) const {
  for (size_t i = 0; i < modalities.size(); ++i)
    if (modalities[i].name == name) return static_cast<int64_t>(i);
  return -1;
}

std::vector<std::string> modality_names(const std::vector<TokenModalityInfo>& mods) {
  std::vector<std::string> names;
  for (const TokenModalityInfo& m : mods) names.push_back(m.name);
  return names;
}

std::vector<std::string> TokenManifest::modality_names() const { return egom2p::modality_names(modalities); }

std::string manifest_path(const std::string& db) { return (fs::path(db) / "manifest.yaml").string(); }

std::string token_index_path(const std::string& db, const std::string& dataset, const std::string& split,
                             int64_t chunk) {
  return (fs::path(db) / dataset / split / chunk_name("index", chunk, "bin")).string();
}

std::string token_shard_path(const std::string& db, const std::string& dataset, const std::string& split,
                             const std::string& modality, int64_t chunk) {
  return (fs::path(db) / dataset / split / chunk_name(modality, chunk, "u16")).string();
}

// ---------------------------------------------------------------------------------------------
// Manifest

TokenManifest read_token_manifest(const std::string& path) {
  EGOM2P_CHECK(fs::exists(path), DataError, "{}: missing (not a token database; run egom2p tokenize)", path);
  const YamlFileParser p(path, "manifest");
  const YAML::Node root = p.load();
  p.check_keys(root, "", {"format", "version", "complete", "shard_clips", "source", "modalities", "datasets"});
  if (p.get<std::string>(root, "format", "format") != "egom2p-tokens")
    p.fail(root["format"], "format", "expected 'egom2p-tokens' (not a token database manifest)");
  TokenManifest m;
  m.version = p.get<int64_t>(root, "version", "version");
  check_version(path, static_cast<uint32_t>(m.version), "token database");
  m.complete = p.get<bool>(root, "complete", "complete");
  m.shard_clips = p.get<int64_t>(root, "shard_clips", "shard_clips");
  if (m.shard_clips < 1) p.fail(root["shard_clips"], "shard_clips", "must be >= 1");
  m.source = p.get<std::string>(root, "source", "source");
  const YAML::Node mods = root["modalities"];
  if (!mods || !mods.IsSequence()) p.fail(mods ? mods : root, "modalities", "expected a list");
  for (size_t i = 0; i < mods.size(); ++i) {
    const std::string key = fmt::format("modalities[{}]", i);
    p.check_keys(mods[i], key, {"name", "codebook_size", "grid", "tokenizer", "tokenizer_id"});
    TokenModalityInfo t;
    t.name = p.get<std::string>(mods[i], "name", key + ".name");
    t.layout.codebook_size = p.get<int64_t>(mods[i], "codebook_size", key + ".codebook_size");
    if (t.layout.codebook_size < 1 || t.layout.codebook_size > 65536)
      p.fail(mods[i]["codebook_size"], key + ".codebook_size", "must be in [1, 65536] (tokens are uint16)");
    t.layout.grid = p.get<std::vector<int64_t>>(mods[i], "grid", key + ".grid");
    t.tokenizer = p.get<std::string>(mods[i], "tokenizer", key + ".tokenizer");
    t.tokenizer_id = p.get<std::string>(mods[i], "tokenizer_id", key + ".tokenizer_id");
    m.modalities.push_back(std::move(t));
  }
  const YAML::Node sets = root["datasets"];
  if (!sets || !sets.IsSequence()) p.fail(sets ? sets : root, "datasets", "expected a list");
  for (size_t i = 0; i < sets.size(); ++i) {
    const std::string key = fmt::format("datasets[{}]", i);
    p.check_keys(sets[i], key, {"name", "splits"});
    TokenDatasetInfo d;
    d.name = p.get<std::string>(sets[i], "name", key + ".name");
    const YAML::Node splits = sets[i]["splits"];
    if (!splits || !splits.IsSequence()) p.fail(splits ? splits : sets[i], key + ".splits", "expected a list");
    for (size_t j = 0; j < splits.size(); ++j) {
      const std::string sk = fmt::format("{}.splits[{}]", key, j);
      p.check_keys(splits[j], sk, {"name", "clips", "chunks", "clips_with"});
      TokenSplitInfo s;
      s.name = p.get<std::string>(splits[j], "name", sk + ".name");
      s.clips = p.get<int64_t>(splits[j], "clips", sk + ".clips");
      s.chunks = p.get<int64_t>(splits[j], "chunks", sk + ".chunks");
      s.clips_with = p.get<std::vector<int64_t>>(splits[j], "clips_with", sk + ".clips_with");
      if (s.clips_with.size() != m.modalities.size())
        p.fail(splits[j]["clips_with"], sk + ".clips_with",
               fmt::format("{} counts for {} modalities", s.clips_with.size(), m.modalities.size()));
      d.splits.push_back(std::move(s));
    }
    m.datasets.push_back(std::move(d));
  }
  return m;
}

std::string format_token_manifest(const TokenManifest& m) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "format" << YAML::Value << "egom2p-tokens";
  e << YAML::Key << "version" << YAML::Value << m.version;
  e << YAML::Key << "complete" << YAML::Value << m.complete;
  e << YAML::Key << "shard_clips" << YAML::Value << m.shard_clips;
  e << YAML::Key << "source" << YAML::Value << YAML::DoubleQuoted << m.source;
  e << YAML::Key << "modalities" << YAML::Value << YAML::BeginSeq;
  for (const auto& t : m.modalities) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << t.name;
    e << YAML::Key << "codebook_size" << YAML::Value << t.layout.codebook_size;
    e << YAML::Key << "grid" << YAML::Value << YAML::Flow << t.layout.grid;
    e << YAML::Key << "tokenizer" << YAML::Value << YAML::DoubleQuoted << t.tokenizer;
    e << YAML::Key << "tokenizer_id" << YAML::Value << t.tokenizer_id << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "datasets" << YAML::Value << YAML::BeginSeq;
  for (const auto& d : m.datasets) {
    e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << d.name;
    e << YAML::Key << "splits" << YAML::Value << YAML::BeginSeq;
    for (const auto& s : d.splits) {
      e << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << s.name;
      e << YAML::Key << "clips" << YAML::Value << s.clips << YAML::Key << "chunks" << YAML::Value << s.chunks;
      e << YAML::Key << "clips_with" << YAML::Value << YAML::Flow << s.clips_with << YAML::EndMap;
    }
    e << YAML::EndSeq << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  return "# egom2p token database (design.md §6); written by egom2p tokenize\n" + std::string(e.c_str()) + "\n";
}

}  // namespace egom2p
