#include "framework/token_store.h"

#include "framework/atomic_write.h"
#include "framework/crc32c.h"
#include "framework/error.h"
#include "framework/file_read.h"
#include "framework/mapped_file.h"
#include "framework/text_util.h"
#include "framework/yaml_file_parser.h"

#include <ATen/ATen.h>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

namespace egom2p {
namespace fs = std::filesystem;

// Binary layouts (little-endian, as on every host LibTorch runs on).
//   index: "EGOTKIDX" u32 version u32 modalities u64 clips u64 body_bytes u32 body_crc u32 header_crc
//          (CRC of bytes 0..36), then per clip: u16 id length, id bytes, modalities x i32 row.
//   shard: "EGOTKSHD" u32 version u32 header_crc (CRC of bytes 16..64) u64 rows u64 tokens_per_row
//          u64 codebook_size u32 payload_crc, zeros to byte 64, then rows x tokens_per_row u16.
namespace {

constexpr char kIndexMagic[8] = {'E', 'G', 'O', 'T', 'K', 'I', 'D', 'X'};
constexpr char kShardMagic[8] = {'E', 'G', 'O', 'T', 'K', 'S', 'H', 'D'};
constexpr size_t kIndexHeader = 40;
constexpr size_t kShardHeader = 64;

template <class T>
void put(std::string& out, size_t at, T v) {
  std::memcpy(out.data() + at, &v, sizeof(T));
}
template <class T>
T get(const unsigned char* p, size_t at) {
  T v;
  std::memcpy(&v, p + at, sizeof(T));
  return v;
}

void check_version(const std::string& path, uint32_t version, const char* what) {
  EGOM2P_CHECK(version == kTokenFormatVersion, DataError,
               "{}: {} format version {}; this build reads version {} (re-run egom2p tokenize into a new folder)",
               path, what, version, kTokenFormatVersion);
}

std::string chunk_name(const std::string& stem, int64_t chunk, const char* ext) {
  return fmt::format("{}-{:05d}.{}", stem, chunk, ext);
}

}  // namespace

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

// ---------------------------------------------------------------------------------------------
// Chunk index

std::vector<int64_t> TokenChunkIndex::shard_rows(int64_t num_modalities) const {
  std::vector<int64_t> n(static_cast<size_t>(num_modalities), 0);
  for (const auto& r : rows)
    for (int64_t m = 0; m < num_modalities; ++m)
      if (r[static_cast<size_t>(m)] >= 0) ++n[static_cast<size_t>(m)];
  return n;
}

void write_token_index(const std::string& path, const TokenChunkIndex& index, int64_t num_modalities) {
  TORCH_CHECK(index.rows.size() == index.ids.size(), "index: one row list per clip");
  std::string body;
  for (size_t c = 0; c < index.ids.size(); ++c) {
    const std::string& id = index.ids[c];
    TORCH_CHECK(id.size() < 65536 && index.rows[c].size() == static_cast<size_t>(num_modalities), "index entry");
    const auto len = static_cast<uint16_t>(id.size());
    body.append(reinterpret_cast<const char*>(&len), 2).append(id);
    body.append(reinterpret_cast<const char*>(index.rows[c].data()), 4 * index.rows[c].size());
  }
  std::string out(kIndexHeader, '\0');
  std::memcpy(out.data(), kIndexMagic, 8);
  put<uint32_t>(out, 8, static_cast<uint32_t>(kTokenFormatVersion));
  put<uint32_t>(out, 12, static_cast<uint32_t>(num_modalities));
  put<uint64_t>(out, 16, index.ids.size());
  put<uint64_t>(out, 24, body.size());
  put<uint32_t>(out, 32, crc32c(body));
  put<uint32_t>(out, 36, crc32c(out.data(), 36));
  fs::create_directories(fs::path(path).parent_path());
  write_file_atomic(path, out + body);
}

TokenChunkIndex read_token_index(const std::string& path, int64_t num_modalities) {
  const std::string data = read_file(path);
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  EGOM2P_CHECK(data.size() >= kIndexHeader && std::memcmp(p, kIndexMagic, 8) == 0, DataError,
               "{}: not a token index (bad magic or shorter than its header)", path);
  check_version(path, get<uint32_t>(p, 8), "token index");
  EGOM2P_CHECK(get<uint32_t>(p, 36) == crc32c(p, 36), DataError, "{}: header checksum mismatch (damaged file)", path);
  EGOM2P_CHECK(get<uint32_t>(p, 12) == static_cast<uint32_t>(num_modalities), DataError,
               "{}: indexes {} modalities, the manifest lists {}", path, get<uint32_t>(p, 12), num_modalities);
  const uint64_t clips = get<uint64_t>(p, 16), body = get<uint64_t>(p, 24);
  EGOM2P_CHECK(data.size() == kIndexHeader + body, DataError, "{}: truncated: {} bytes, the header says {}", path,
               data.size(), kIndexHeader + body);
  EGOM2P_CHECK(get<uint32_t>(p, 32) == crc32c(p + kIndexHeader, body), DataError,
               "{}: checksum mismatch (damaged file)", path);
  TokenChunkIndex index;
  size_t at = kIndexHeader;
  const size_t row_bytes = 4 * static_cast<size_t>(num_modalities);
  for (uint64_t c = 0; c < clips; ++c) {
    EGOM2P_CHECK(at + 2 <= data.size(), DataError, "{}: entry {} runs past the end", path, c);
    const size_t len = get<uint16_t>(p, at);
    EGOM2P_CHECK(at + 2 + len + row_bytes <= data.size(), DataError, "{}: entry {} runs past the end", path, c);
    index.ids.emplace_back(data, at + 2, len);
    std::vector<int32_t> rows(static_cast<size_t>(num_modalities));
    std::memcpy(rows.data(), p + at + 2 + len, row_bytes);
    index.rows.push_back(std::move(rows));
    at += 2 + len + row_bytes;
  }
  EGOM2P_CHECK(at == data.size(), DataError, "{}: {} bytes after the last entry", path, data.size() - at);
  return index;
}

// ---------------------------------------------------------------------------------------------
// Shards

void write_token_shard(const std::string& path, const uint16_t* tokens, int64_t rows, int64_t tokens_per_row,
                       int64_t codebook_size) {
  const size_t n = static_cast<size_t>(rows * tokens_per_row);
  for (size_t i = 0; i < n; ++i)
    TORCH_CHECK(tokens[i] < codebook_size, "token ", tokens[i], " >= codebook size ", codebook_size, " for ", path);
  std::string header(kShardHeader, '\0');
  std::memcpy(header.data(), kShardMagic, 8);
  put<uint32_t>(header, 8, static_cast<uint32_t>(kTokenFormatVersion));
  put<uint64_t>(header, 16, static_cast<uint64_t>(rows));
  put<uint64_t>(header, 24, static_cast<uint64_t>(tokens_per_row));
  put<uint64_t>(header, 32, static_cast<uint64_t>(codebook_size));
  put<uint32_t>(header, 40, crc32c(tokens, 2 * n));
  put<uint32_t>(header, 12, crc32c(header.data() + 16, kShardHeader - 16));
  fs::create_directories(fs::path(path).parent_path());
  AtomicFile f(path);
  f.stream().write(header.data(), static_cast<std::streamsize>(header.size()));
  f.stream().write(reinterpret_cast<const char*>(tokens), static_cast<std::streamsize>(2 * n));
  f.commit();
}

TokenShard::TokenShard(const std::string& path, int64_t tokens_per_row, int64_t codebook_size)
    : file_(std::make_unique<MappedFile>(path)), tokens_per_row_(tokens_per_row) {
  const unsigned char* p = file_->data();
  EGOM2P_CHECK(file_->size() >= kShardHeader && std::memcmp(p, kShardMagic, 8) == 0, DataError,
               "{}: not a token shard (bad magic or shorter than its header)", path);
  check_version(path, get<uint32_t>(p, 8), "token shard");
  EGOM2P_CHECK(get<uint32_t>(p, 12) == crc32c(p + 16, kShardHeader - 16), DataError,
               "{}: header checksum mismatch (damaged file)", path);
  rows_ = static_cast<int64_t>(get<uint64_t>(p, 16));
  const auto tpr = static_cast<int64_t>(get<uint64_t>(p, 24));
  const auto codes = static_cast<int64_t>(get<uint64_t>(p, 32));
  EGOM2P_CHECK(tpr == tokens_per_row && codes == codebook_size, DataError,
               "{}: rows of {} tokens of {} codes; the manifest says {} tokens of {} codes", path, tpr, codes,
               tokens_per_row, codebook_size);
  const uint64_t expected = kShardHeader + 2 * static_cast<uint64_t>(rows_ * tpr);
  EGOM2P_CHECK(file_->size() == expected, DataError,
               "{}: truncated: {} bytes, its header says {} rows of {} tokens ({} bytes)", path, file_->size(), rows_,
               tpr, expected);
  crc_ = get<uint32_t>(p, 40);
}

TokenShard::~TokenShard() = default;

const uint16_t* TokenShard::row(int64_t r) const {
  TORCH_CHECK(r >= 0 && r < rows_, "shard row ", r, " of ", rows_, " in ", file_->path());
  return reinterpret_cast<const uint16_t*>(file_->data() + kShardHeader) + r * tokens_per_row_;
}

void TokenShard::release() const { file_->release(); }

void TokenShard::verify() const {
  const uint32_t crc = file_crc32c(file_->path(), kShardHeader, file_->size() - kShardHeader);
  EGOM2P_CHECK(crc == crc_, DataError, "{}: checksum mismatch (damaged file: {:08x} read, {:08x} written)",
               file_->path(), crc, crc_);
}

// ---------------------------------------------------------------------------------------------
// Writer

namespace {
bool same_tokenizers(const std::vector<TokenModalityInfo>& a, const std::vector<TokenModalityInfo>& b,
                     std::string& why) {
  if (a.size() != b.size()) {
    why = fmt::format("{} modalities, the config gives {}", a.size(), b.size());
    return false;
  }
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].name != b[i].name || a[i].layout.codebook_size != b[i].layout.codebook_size ||
        a[i].layout.grid != b[i].layout.grid ||
        a[i].tokenizer_id != b[i].tokenizer_id) {
      why = fmt::format("modality {} was tokenized as '{}' ({} codes, grid {}, tokenizer {} [{}]); the config gives "
                        "'{}' ({} codes, grid {}, tokenizer {} [{}])",
                        i, a[i].name, a[i].layout.codebook_size, a[i].layout.grid_string(), a[i].tokenizer,
                        a[i].tokenizer_id, b[i].name, b[i].layout.codebook_size, b[i].layout.grid_string(), b[i].tokenizer,
                        b[i].tokenizer_id);
      return false;
    }
  }
  return true;
}
}  // namespace

TokenDatabaseWriter::TokenDatabaseWriter(std::string db, std::vector<TokenModalityInfo> modalities,
                                         int64_t shard_clips, std::string source)
    : db_(std::move(db)) {
  TORCH_CHECK(shard_clips >= 1, "shard_clips >= 1");
  for (const auto& m : modalities)
    EGOM2P_CHECK(m.layout.codebook_size >= 1 && m.layout.codebook_size <= 65536, UsageError,
                 "modality {}: {} codes do not fit the database's uint16 tokens", m.name, m.layout.codebook_size);
  const std::string mpath = manifest_path(db_);
  if (fs::exists(mpath)) {  // continue it, but only with the same tokenizers
    const TokenManifest old = read_token_manifest(mpath);
    std::string why;
    EGOM2P_CHECK(same_tokenizers(old.modalities, modalities, why), DataError,
                 "{}: the database was made with other tokenizers: {}. Write to another folder, or delete this one",
                 mpath, why);
    EGOM2P_CHECK(old.shard_clips == shard_clips, DataError,
                 "{}: the database has {} clips per shard, the config asks for {}", mpath, old.shard_clips,
                 shard_clips);
  }
  manifest_.shard_clips = shard_clips;
  manifest_.source = std::move(source);
  manifest_.modalities = std::move(modalities);
  manifest_.complete = false;
  fs::create_directories(db_);
  write_file_atomic(mpath, format_token_manifest(manifest_));  // a reader refuses it until finish()
}

TokenSplitInfo& TokenDatabaseWriter::split_info(const std::string& dataset, const std::string& split) {
  auto d = std::find_if(manifest_.datasets.begin(), manifest_.datasets.end(),
                        [&](const TokenDatasetInfo& x) { return x.name == dataset; });
  if (d == manifest_.datasets.end()) d = manifest_.datasets.insert(d, TokenDatasetInfo{dataset, {}});
  for (auto& s : d->splits)
    if (s.name == split) return s;
  d->splits.push_back(TokenSplitInfo{split, 0, 0, std::vector<int64_t>(manifest_.modalities.size(), 0)});
  return d->splits.back();
}

void TokenDatabaseWriter::record(const std::string& dataset, const std::string& split, const TokenChunkIndex& index) {
  TokenSplitInfo& s = split_info(dataset, split);
  s.clips += static_cast<int64_t>(index.ids.size());
  const auto n = index.shard_rows(static_cast<int64_t>(manifest_.modalities.size()));
  for (size_t m = 0; m < n.size(); ++m) s.clips_with[m] += n[m];
}

bool TokenDatabaseWriter::has_chunk(const std::string& dataset, const std::string& split, int64_t chunk,
                                    const std::vector<std::string>& ids) {
  const std::string path = token_index_path(db_, dataset, split, chunk);
  if (!fs::exists(path)) return false;
  const auto num_mod = static_cast<int64_t>(manifest_.modalities.size());
  TokenChunkIndex index;
  try {
    index = read_token_index(path, num_mod);
  } catch (const DataError&) {
    return false;  // damaged: redone
  }
  if (index.ids != ids) return false;  // the clips changed since
  const auto rows = index.shard_rows(num_mod);
  for (int64_t m = 0; m < num_mod; ++m) {
    if (rows[static_cast<size_t>(m)] == 0) continue;
    const auto& info = manifest_.modalities[static_cast<size_t>(m)];
    try {
      const TokenShard shard(token_shard_path(db_, dataset, split, info.name, chunk), info.layout.num_tokens(),
                             info.layout.codebook_size);
      if (shard.rows() != rows[static_cast<size_t>(m)]) return false;
    } catch (const Error&) {
      return false;
    }
  }
  record(dataset, split, index);
  return true;
}

void TokenDatabaseWriter::write_chunk(const std::string& dataset, const std::string& split, int64_t chunk,
                                      const TokenChunkIndex& index, const std::vector<std::vector<uint16_t>>& tokens) {
  const auto num_mod = static_cast<int64_t>(manifest_.modalities.size());
  TORCH_CHECK(static_cast<int64_t>(tokens.size()) == num_mod, "write_chunk: one token list per modality");
  TORCH_CHECK(static_cast<int64_t>(index.ids.size()) <= manifest_.shard_clips, "write_chunk: chunk too large");
  const auto rows = index.shard_rows(num_mod);
  for (int64_t m = 0; m < num_mod; ++m) {
    const auto& info = manifest_.modalities[static_cast<size_t>(m)];
    const auto& t = tokens[static_cast<size_t>(m)];
    TORCH_CHECK(static_cast<int64_t>(t.size()) == rows[static_cast<size_t>(m)] * info.layout.num_tokens(),
                "write_chunk: ", info.name, " has ", t.size(), " tokens for ", rows[static_cast<size_t>(m)], " rows");
    const std::string path = token_shard_path(db_, dataset, split, info.name, chunk);
    if (rows[static_cast<size_t>(m)] == 0) {
      fs::remove(path);  // a stale shard of an earlier run
      continue;
    }
    write_token_shard(path, t.data(), rows[static_cast<size_t>(m)], info.layout.num_tokens(), info.layout.codebook_size);
  }
  write_token_index(token_index_path(db_, dataset, split, chunk), index, num_mod);  // last: marks the chunk whole
  record(dataset, split, index);
}

void TokenDatabaseWriter::end_split(const std::string& dataset, const std::string& split, int64_t chunks) {
  split_info(dataset, split).chunks = chunks;
  // Chunks past the end (the split had more clips in an earlier run) would otherwise linger.
  for (int64_t c = chunks;; ++c) {
    const std::string index = token_index_path(db_, dataset, split, c);
    if (!fs::exists(index)) break;
    fs::remove(index);
    for (const auto& m : manifest_.modalities) fs::remove(token_shard_path(db_, dataset, split, m.name, c));
  }
}

void TokenDatabaseWriter::finish() {
  manifest_.complete = true;
  write_file_atomic(manifest_path(db_), format_token_manifest(manifest_));
}

// ---------------------------------------------------------------------------------------------
// Reader

TokenDatabase::TokenDatabase(const std::string& db, const std::string& split) : db_(db), split_(split) {
  const std::string mpath = manifest_path(db);
  manifest_ = read_token_manifest(mpath);
  EGOM2P_CHECK(manifest_.complete, DataError,
               "{}: the database is unfinished (egom2p tokenize was stopped?); run egom2p tokenize again to finish it",
               mpath);
  const auto num_mod = static_cast<int64_t>(manifest_.modalities.size());
  for (const auto& d : manifest_.datasets) {
    DatasetPart part;
    if (const TokenSplitInfo* s = d.split(split)) {
      part.shards.resize(static_cast<size_t>(s->chunks));
      for (int64_t c = 0; c < s->chunks; ++c) {
        const TokenChunkIndex index = read_token_index(token_index_path(db, d.name, split, c), num_mod);
        part.shards[static_cast<size_t>(c)].resize(static_cast<size_t>(num_mod));
        for (size_t i = 0; i < index.ids.size(); ++i) {
          part.ids.push_back(index.ids[i]);
          part.clips.push_back(ClipRef{static_cast<int32_t>(c), index.rows[i]});
        }
      }
      EGOM2P_CHECK(static_cast<int64_t>(part.ids.size()) == s->clips, DataError,
                   "{}: {} / {} lists {} clips, its index files hold {}", mpath, d.name, split, s->clips,
                   part.ids.size());
    }
    parts_.push_back(std::move(part));
  }
}

TokenDatabase::~TokenDatabase() = default;

std::vector<int64_t> TokenDatabase::dataset_sizes() const {
  std::vector<int64_t> n;
  for (const auto& p : parts_) n.push_back(static_cast<int64_t>(p.ids.size()));
  return n;
}

const std::string& TokenDatabase::clip_id(int64_t dataset, int64_t clip) const {
  return parts_.at(static_cast<size_t>(dataset)).ids.at(static_cast<size_t>(clip));
}

const TokenShard& TokenDatabase::shard(int64_t dataset, int32_t chunk, int64_t modality) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto& slot = parts_[static_cast<size_t>(dataset)].shards[static_cast<size_t>(chunk)][static_cast<size_t>(modality)];
  if (!slot) {
    const auto& info = manifest_.modalities[static_cast<size_t>(modality)];
    const auto& d = manifest_.datasets[static_cast<size_t>(dataset)];
    auto s = std::make_unique<TokenShard>(token_shard_path(db_, d.name, split_, info.name, chunk), info.layout.num_tokens(),
                                          info.layout.codebook_size);
    s->verify();  // first use
    slot = std::move(s);
  }
  return *slot;
}

void TokenDatabase::count_read(const std::vector<const TokenShard*>& read) const {
  std::lock_guard<std::mutex> lock(mutex_);
  touched_.insert(touched_.end(), read.begin(), read.end());
  if (++reads_ % kReleaseEvery != 0) return;
  std::sort(touched_.begin(), touched_.end());
  touched_.erase(std::unique(touched_.begin(), touched_.end()), touched_.end());
  for (const TokenShard* s : touched_) s->release();
  touched_.clear();
}

std::vector<at::Tensor> TokenDatabase::tokens(int64_t dataset, int64_t clip) const {
  const DatasetPart& part = parts_.at(static_cast<size_t>(dataset));
  const ClipRef& ref = part.clips.at(static_cast<size_t>(clip));
  std::vector<at::Tensor> out(manifest_.modalities.size());
  std::vector<const TokenShard*> read;
  for (size_t m = 0; m < out.size(); ++m) {
    const int32_t row = ref.rows[m];
    if (row < 0) continue;
    const TokenShard& s = shard(dataset, ref.chunk, static_cast<int64_t>(m));
    read.push_back(&s);
    EGOM2P_CHECK(row < s.rows(), DataError, "{}: clip {} refers to row {} of a {}-row shard",
                 token_index_path(db_, manifest_.datasets[static_cast<size_t>(dataset)].name, split_, ref.chunk),
                 part.ids[static_cast<size_t>(clip)], row, s.rows());
    const int64_t n = manifest_.modalities[m].layout.num_tokens();
    at::Tensor t = at::empty({n}, at::kLong);
    const uint16_t* src = s.row(row);
    int64_t* dst = t.data_ptr<int64_t>();
    for (int64_t i = 0; i < n; ++i) dst[i] = src[i];
    out[m] = t;
  }
  count_read(read);
  return out;
}

void TokenDatabase::require(const std::string& name, const TokenLayout& layout) const {
  const std::string mpath = manifest_path(db_);
  const int64_t m = manifest_.modality_index(name);
  std::vector<std::string> names;
  for (const auto& t : manifest_.modalities) names.push_back(t.name);
  EGOM2P_CHECK(m >= 0, DataError, "{}: no modality '{}' (the database has: {})", mpath, name, join(names, ", "));
  const auto& t = manifest_.modalities[static_cast<size_t>(m)];
  EGOM2P_CHECK(t.layout.codebook_size == layout.codebook_size && t.layout.grid == layout.grid, DataError,
               "{}: '{}' was tokenized with {} codes on a {} grid; the config expects {} codes on {}", mpath, name,
               t.layout.codebook_size, t.layout.grid_string(), layout.codebook_size, layout.grid_string());
}

TokenVerifyReport verify_token_database(const std::string& db) {
  const std::string mpath = manifest_path(db);
  const TokenManifest m = read_token_manifest(mpath);
  EGOM2P_CHECK(m.complete, DataError, "{}: the database is unfinished; run egom2p tokenize again to finish it", mpath);
  const auto num_mod = static_cast<int64_t>(m.modalities.size());
  TokenVerifyReport r;
  for (const auto& d : m.datasets)
    for (const auto& s : d.splits) {
      std::vector<int64_t> with(static_cast<size_t>(num_mod), 0);
      int64_t clips = 0;
      for (int64_t c = 0; c < s.chunks; ++c) {
        const std::string ipath = token_index_path(db, d.name, s.name, c);
        const TokenChunkIndex index = read_token_index(ipath, num_mod);
        ++r.indexes;
        r.bytes += static_cast<int64_t>(fs::file_size(ipath));
        clips += static_cast<int64_t>(index.ids.size());
        const auto rows = index.shard_rows(num_mod);
        for (int64_t k = 0; k < num_mod; ++k) {
          with[static_cast<size_t>(k)] += rows[static_cast<size_t>(k)];
          if (rows[static_cast<size_t>(k)] == 0) continue;
          const auto& info = m.modalities[static_cast<size_t>(k)];
          const std::string spath = token_shard_path(db, d.name, s.name, info.name, c);
          const TokenShard shard(spath, info.layout.num_tokens(), info.layout.codebook_size);
          EGOM2P_CHECK(shard.rows() == rows[static_cast<size_t>(k)], DataError,
                       "{}: {} rows; its index {} lists {}", spath, shard.rows(), ipath, rows[static_cast<size_t>(k)]);
          shard.verify();
          ++r.shards;
          r.bytes += static_cast<int64_t>(fs::file_size(spath));
        }
      }
      EGOM2P_CHECK(clips == s.clips && with == s.clips_with, DataError,
                   "{}: {} / {}: the manifest's clip counts do not match the index files ({} clips)", mpath, d.name,
                   s.name, clips);
    }
  return r;
}

}  // namespace egom2p
