// The token database format (design.md §6): round trip, resumption, and a clear error naming the
// file for each kind of damage (flipped byte, truncation, other version, other tokenizer).
#include "framework/tokens/token_store.h"
#include "framework/runtime/error.h"
#include "framework/tokens/sample_stream.h"
#include "framework/util/crc32c.h"
#include "tests/test_support.h"

#include <ATen/ATen.h>

#include <cstring>
#include <fstream>

using namespace egom2p;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

TokenModalityInfo modality_info(std::string name, std::vector<int64_t> grid, int64_t codes, std::string id) {
  TokenModalityInfo m;
  m.name = name;
  m.layout.grid = std::move(grid);
  m.layout.codebook_size = codes;
  m.tokenizer = name + ".pt";
  m.tokenizer_id = std::move(id);
  return m;
}

// Built field by field: GCC 12 warns (-Wmaybe-uninitialized, a false positive) on the nested
// braced initializer of this aggregate once the TU is large enough to inline it.
std::vector<TokenModalityInfo> modalities() {
  return {modality_info("vid", {2, 2, 2}, 1000, "crc32c:00000001"), modality_info("seq", {5}, 256, "crc32c:00000002")};
}

// The tokens the fixture writes for clip c of modality m: a pattern that differs per clip.
std::vector<uint16_t> tokens_of(int64_t c, int64_t m, const TokenModalityInfo& info) {
  std::vector<uint16_t> t;
  for (int64_t i = 0; i < info.layout.num_tokens(); ++i)
    t.push_back(static_cast<uint16_t>((c * 37 + i * 11 + m * 5) % info.layout.codebook_size));
  return t;
}

// Dataset "a": 5 clips in chunks of 2 (2 + 2 + 1), clip 3 without "seq"; dataset "b": 2 clips.
void write_db(const std::string& db, std::vector<TokenModalityInfo> mods = modalities()) {
  TokenDatabaseWriter w(db, mods, 2, "clips");
  for (const auto& [name, n] : std::vector<std::pair<std::string, int64_t>>{{"a", 5}, {"b", 2}}) {
    int64_t chunk = 0;
    for (int64_t first = 0; first < n; first += 2, ++chunk) {
      TokenChunkIndex index;
      std::vector<std::vector<uint16_t>> tokens(2);
      for (int64_t c = first; c < std::min<int64_t>(n, first + 2); ++c) {
        index.ids.push_back(fmt::format("clip{}", c));
        std::vector<int32_t> rows{-1, -1};
        for (int64_t m = 0; m < 2; ++m) {
          if (name == "a" && c == 3 && m == 1) continue;
          rows[m] = static_cast<int32_t>(tokens[m].size() / mods[m].layout.num_tokens());
          const auto t = tokens_of(c, m, mods[m]);
          tokens[m].insert(tokens[m].end(), t.begin(), t.end());
        }
        index.rows.push_back(rows);
      }
      w.write_chunk(name, "train", chunk, index, tokens);
    }
    w.end_split(name, "train", chunk);
  }
  w.finish();
}

void flip_byte(const fs::path& file, std::streamoff at) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(at);
  char c;
  f.get(c);
  f.seekp(at);
  f.put(static_cast<char>(c ^ 0x10));
}

template <class F>
std::string error_of(F f) {
  return test::error_message<DataError>(f);
}

}  // namespace

TEST_CASE("crc32c: the standard check value and RFC 3720 vectors, incremental", "[unit][tokendb]") {
  CHECK(crc32c(std::string_view("123456789")) == 0xE3069283u);
  const std::string zeros(32, '\0'), ones(32, '\xff');
  std::string ramp;
  for (int i = 0; i < 32; ++i) ramp.push_back(static_cast<char>(i));
  CHECK(crc32c(zeros) == 0x8A9136AAu);
  CHECK(crc32c(ones) == 0x62A8AB43u);
  CHECK(crc32c(ramp) == 0x46DD794Eu);
  CHECK(crc32c(std::string_view(ramp).substr(13), crc32c(std::string_view(ramp).substr(0, 13))) == 0x46DD794Eu);
  CHECK(mask_crc32c(0) == 0xa282ead8u);
}

TEST_CASE("token database: what is written reads back, per dataset, chunk and modality", "[unit][tokendb]") {
  test::TempDir dir;
  const std::string db = (dir / "db").string();
  write_db(db);
  const TokenDatabase t(db, "train");
  CHECK(t.dataset_sizes() == std::vector<int64_t>{5, 2});
  CHECK(t.num_modalities() == 2);
  CHECK(t.clip_id(0, 4) == "clip4");
  const auto mods = modalities();
  for (int64_t d = 0; d < 2; ++d)
    for (int64_t c = 0; c < t.dataset_sizes()[d]; ++c) {
      const auto tok = t.tokens(d, c);
      for (int64_t m = 0; m < 2; ++m) {
        if (d == 0 && c == 3 && m == 1) {
          CHECK_FALSE(tok[m].defined());
          continue;
        }
        const auto want = tokens_of(c, m, mods[m]);
        REQUIRE(tok[m].numel() == static_cast<int64_t>(want.size()));
        for (size_t i = 0; i < want.size(); ++i) CHECK(tok[m][static_cast<int64_t>(i)].item<int64_t>() == want[i]);
      }
    }
  const TokenManifest m = t.manifest();
  CHECK(m.complete);
  REQUIRE(m.datasets.size() == 2);
  CHECK(m.datasets[0].splits[0].clips == 5);
  CHECK(m.datasets[0].splits[0].chunks == 3);
  CHECK(m.datasets[0].splits[0].clips_with == std::vector<int64_t>{5, 4});
  const TokenVerifyReport r = verify_token_database(db);
  CHECK(r.indexes == 4);  // a: 2 + 2 + 1 clips, b: 2
  CHECK(r.shards == 8);
  // A split nobody wrote has no clips (and is never drawn).
  CHECK(TokenDatabase(db, "val").dataset_sizes() == std::vector<int64_t>{0, 0});
  // The database is a token source for the sampler: a missing modality is never selected.
  SamplerConfig sc;
  sc.input_budget = 6;
  sc.target_budget = 6;
  const DirichletSampler sampler(sc);
  const SampleStream stream(t, sampler, 7);
  for (int64_t k = 0; k < 50; ++k) {
    const TokenSample s = stream.sample(k);
    if (s.dataset == 0 && s.clip == 3) CHECK(s.selection[1].input.empty());
  }
  const TokenBatch b = stream.batch(0, 4);
  CHECK(b.input_tokens.sizes() == at::IntArrayRef({4, 6}));
}

TEST_CASE("token database: a resumed writer keeps whole chunks and redoes changed ones", "[unit][tokendb]") {
  test::TempDir dir;
  const std::string db = (dir / "db").string();
  write_db(db);
  TokenDatabaseWriter w(db, modalities(), 2, "clips");
  CHECK(w.has_chunk("a", "train", 0, {"clip0", "clip1"}));
  CHECK_FALSE(w.has_chunk("a", "train", 0, {"clip0", "clipX"}));  // the clips changed
  fs::remove(token_shard_path(db, "a", "train", "seq", 1));
  CHECK_FALSE(w.has_chunk("a", "train", 1, {"clip2", "clip3"}));  // a shard is missing
  CHECK_THAT(error_of([&] { TokenDatabase(db, "train"); }), Contains("manifest.yaml: the database is unfinished"));
}

TEST_CASE("token database: damage gives a clear error naming the file", "[unit][tokendb]") {
  test::TempDir dir;
  const std::string db = (dir / "db").string();
  write_db(db);
  const fs::path shard = token_shard_path(db, "a", "train", "vid", 1);
  const fs::path index = token_index_path(db, "a", "train", 1);

  SECTION("a flipped byte in a shard's tokens") {
    flip_byte(shard, 64 + 5);
    const TokenDatabase t(db, "train");  // shards are checked on first use
    CHECK_THAT(error_of([&] { t.tokens(0, 2); }), Contains(shard.string() + ": checksum mismatch"));
    CHECK_THAT(error_of([&] { verify_token_database(db); }), Contains(shard.string() + ": checksum mismatch"));
  }
  SECTION("a flipped byte in a shard's header") {
    flip_byte(shard, 20);
    CHECK_THAT(error_of([&] { verify_token_database(db); }), Contains(shard.string() + ": header checksum mismatch"));
  }
  SECTION("a flipped byte in an index") {
    flip_byte(index, 45);
    CHECK_THAT(error_of([&] { TokenDatabase(db, "train"); }), Contains(index.string() + ": checksum mismatch"));
  }
  SECTION("a truncated shard") {
    fs::resize_file(shard, fs::file_size(shard) - 3);
    CHECK_THAT(error_of([&] { verify_token_database(db); }), Contains(shard.string() + ": truncated"));
  }
  SECTION("a truncated index") {
    fs::resize_file(index, 20);
    CHECK_THAT(error_of([&] { TokenDatabase(db, "train"); }), Contains(index.string() + ": not a token index"));
  }
  SECTION("another format version") {
    flip_byte(shard, 9);  // the version's second byte: 1 -> 4097
    CHECK_THAT(error_of([&] { verify_token_database(db); }),
               Contains(shard.string() + ": token shard format version 4097; this build reads version 1"));
    const std::string manifest = manifest_path(db);
    std::string text = test::read_text(manifest);
    text.replace(text.find("version: 1"), 10, "version: 2");
    test::write_text(manifest, text);
    CHECK_THAT(error_of([&] { TokenDatabase(db, "train"); }),
               Contains(manifest + ": token database format version 2; this build reads version 1"));
  }
  SECTION("an unfinished database, manifest counts that the index files contradict") {
    const std::string manifest = manifest_path(db);
    const std::string text = test::read_text(manifest);
    std::string unfinished = text;
    unfinished.replace(unfinished.find("complete: true"), 14, "complete: false");
    test::write_text(manifest, unfinished);
    CHECK_THAT(error_of([&] { verify_token_database(db); }),
               Contains(manifest + ": the database is unfinished; run egom2p tokenize again to finish it"));
    std::string counted = text;
    counted.replace(counted.find("clips: 5"), 8, "clips: 6");
    test::write_text(manifest, counted);
    CHECK_THAT(error_of([&] { verify_token_database(db); }),
               Contains(manifest + ": a / train: the manifest's clip counts do not match the index files (5 clips)"));
    CHECK_THAT(error_of([&] { TokenDatabase(db, "train"); }),
               Contains(manifest + ": a / train lists 6 clips, its index files hold 5"));
  }
  SECTION("index entries that run past the end or leave bytes over (checksums recomputed)") {
    // Chunk 1 of "a" lists clip2 and clip3: entries of 2 + 5 + 2 * 4 = 15 bytes after a 40-byte header.
    const std::string good = test::read_text(index);
    REQUIRE(good.size() == 40 + 30);
    const auto with = [&](uint64_t clips, std::string body) {
      std::string bytes = good.substr(0, 40) + body;
      const uint64_t body_size = body.size();
      const uint32_t body_crc = crc32c(body);
      std::memcpy(bytes.data() + 16, &clips, 8);
      std::memcpy(bytes.data() + 24, &body_size, 8);
      std::memcpy(bytes.data() + 32, &body_crc, 4);
      const uint32_t header_crc = crc32c(bytes.data(), 36);
      std::memcpy(bytes.data() + 36, &header_crc, 4);
      test::write_text(index, bytes);
      return error_of([&] { TokenDatabase(db, "train"); });
    };
    const std::string body = good.substr(40);
    CHECK_THAT(with(3, body), Contains(index.string() + ": entry 2 runs past the end"));
    std::string long_name = body;
    long_name[0] = '\x40';  // the first id claims 64 bytes
    CHECK_THAT(with(2, long_name), Contains(index.string() + ": entry 0 runs past the end"));
    CHECK_THAT(with(1, body), Contains(index.string() + ": 15 bytes after the last entry"));
    CHECK(with(2, body) == "(no error)");
  }
  SECTION("an index row past the end of its shard") {
    TokenChunkIndex damaged = read_token_index(index.string(), 2);
    damaged.rows[0][0] = 5;
    write_token_index(index.string(), damaged, 2);
    const TokenDatabase t(db, "train");
    CHECK_THAT(error_of([&] { t.tokens(0, 2); }),
               Contains(index.string() + ": clip clip2 refers to row 5 of a 2-row shard"));
  }
  SECTION("a shard of another chunk in its place") {
    fs::copy_file(token_shard_path(db, "a", "train", "vid", 2), shard, fs::copy_options::overwrite_existing);
    CHECK_THAT(error_of([&] { verify_token_database(db); }),
               Contains(shard.string() + ": 1 rows; its index " + index.string() + " lists 2"));
  }
  SECTION("a database written with another chunk size") {
    CHECK_THAT(error_of([&] { TokenDatabaseWriter(db, modalities(), 3, "clips"); }),
               Contains(": the database has 2 clips per shard, the config asks for 3"));
  }
  SECTION("other tokenizers than the manifest's") {
    auto other = modalities();
    other[1].tokenizer_id = "crc32c:0badcafe";
    CHECK_THAT(error_of([&] { TokenDatabaseWriter(db, other, 2, "clips"); }),
               Contains(manifest_path(db) + ": the database was made with other tokenizers: modality 1 was tokenized "
                                            "as 'seq' (256 codes, grid 5, tokenizer seq.pt [crc32c:00000002])"));
    const TokenDatabase t(db, "train");
    CHECK_THAT(error_of([&] {
                 t.require("vid", {{5, 8, 8}, 1000});
               }),
               Contains(manifest_path(db) + ": 'vid' was tokenized with 1000 codes on a 2x2x2 grid; the config "
                                            "expects 1000 codes on 5x8x8"));
    CHECK_THAT(error_of([&] {
                 t.require("gaze", {{30}, 256});
               }),
               Contains("no modality 'gaze' (the database has: vid, seq)"));
    CHECK_NOTHROW(t.require("seq", {{5}, 256}));
  }
  SECTION("a shard of another layout than the manifest says") {
    const std::vector<uint16_t> four(8, 1);
    write_token_shard(shard.string(), four.data(), 2, 4, 1000);
    CHECK_THAT(error_of([&] { verify_token_database(db); }),
               Contains(shard.string() + ": rows of 4 tokens of 1000 codes; the manifest says 8 tokens of 1000 codes"));
  }
}
