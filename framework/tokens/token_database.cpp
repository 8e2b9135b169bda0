#include "framework/tokens/token_database.h"
#include "framework/tokens/token_store.h"

#include "framework/config/yaml_file_parser.h"
#include "framework/io/atomic_write.h"
#include "framework/io/file_read.h"
#include "framework/io/mapped_file.h"
#include "framework/runtime/error.h"
#include "framework/tokens/token_format.h"
#include "framework/util/crc32c.h"

#include <ATen/ATen.h>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

namespace egom2p {
namespace fs = std::filesystem;
using namespace token_format;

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

std::string TokenDatabase::where() const { return manifest_path(db_); }

const std::string& TokenDatabase::clip_id(int64_t dataset, int64_t clip) const {
  return parts_.at(static_cast<size_t>(dataset)).ids.at(static_cast<size_t>(clip));
}

const TokenShard& TokenDatabase::shard(int64_t dataset, int32_t chunk, int64_t modality) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto& slot = parts_[static_cast<size_t>(dataset)].shards[static_cast<size_t>(chunk)][static_cast<size_t>(modality)];
  if (!slot) {
    const auto& info = manifest_.modalities[static_cast<size_t>(modality)];
    const auto& d = manifest_.datasets[static_cast<size_t>(dataset)];
    auto s = std::make_unique<TokenShard>(token_shard_path(db_, d.name, split_, info.name, chunk),
                                          info.layout.num_tokens(), info.layout.codebook_size);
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
          EGOM2P_CHECK(shard.rows() == rows[static_cast<size_t>(k)], DataError, "{}: {} rows; its index {} lists {}",
                       spath, shard.rows(), ipath, rows[static_cast<size_t>(k)]);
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
