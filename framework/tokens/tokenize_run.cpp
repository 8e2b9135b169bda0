#include "framework/tokens/tokenize_run.h"

#include "framework/clips/clip_store.h"
#include "framework/io/folder_lock.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "framework/runtime/parallel.h"
#include "framework/runtime/progress_bar.h"
#include "framework/runtime/runtime.h"
#include "framework/util/text_util.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>

namespace egom2p {
namespace {

/// The tokens of the given clips through one binding: [n, num_tokens] uint16 codes, row-major.
std::vector<uint16_t> encode_clips(const TokenizerBinding& b, const std::vector<const Clip*>& clips,
                                   const TokenizeOptions& options, double& read_s, double& encode_s) {
  torch::NoGradGuard no_grad;
  const int64_t n_tok = b.info.layout.num_tokens();
  const int64_t codes = b.info.layout.codebook_size;
  const c10::Device device =
      b.tokenizer->parameters().empty() ? c10::Device(c10::kCPU) : b.tokenizer->parameters().front().device();
  std::vector<uint16_t> out;
  out.reserve(clips.size() * static_cast<size_t>(n_tok));
  const auto batch = static_cast<size_t>(options.batch_size);
  for (size_t first = 0; first < clips.size(); first += batch) {
    const size_t n = std::min(batch, clips.size() - first);
    std::vector<ClipSignal> signals(n);
    auto t0 = std::chrono::steady_clock::now();
    parallel_for(n, options.workers, [&](size_t i) { signals[i] = b.modality->read(*clips[first + i]); });
    read_s += seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    std::vector<at::Tensor> values, valid;
    for (const auto& s : signals) {
      values.push_back(s.values);
      valid.push_back(s.valid);
    }
    const at::Tensor tokens =
        b.tokenizer->encode(at::stack(values).to(device), at::stack(valid).to(device)).to(at::kCPU).contiguous();
    TORCH_CHECK(tokens.dim() == 2 && tokens.size(0) == static_cast<int64_t>(n) && tokens.size(1) == n_tok, b.info.name,
                " tokenizer returned ", tokens.sizes(), " tokens for ", n, " clips of ", n_tok);
    const auto lo = tokens.min().item<int64_t>(), hi = tokens.max().item<int64_t>();
    TORCH_CHECK(lo >= 0 && hi < codes, b.info.name, " tokenizer returned codes in [", lo, ", ", hi,
                "], outside its codebook of ", codes);
    const int64_t* p = tokens.data_ptr<int64_t>();
    for (int64_t i = 0; i < tokens.numel(); ++i) out.push_back(static_cast<uint16_t>(p[i]));
    encode_s += seconds_since(t0);
  }
  return out;
}

/// One dataset's split, clip by clip.
struct SplitWork {
  std::string dataset, split;
  std::vector<std::string> ids;
};

std::vector<SplitWork> plan_work(const ClipStore& store, const std::string& clip_root, const TokenizeOptions& options,
                                 int64_t& total) {
  const std::vector<std::string> datasets = options.datasets.empty() ? store.datasets() : options.datasets;
  EGOM2P_CHECK(!datasets.empty(), DataError, "{}: no datasets (run egom2p curate first)", clip_root);
  for (const auto& d : datasets)
    EGOM2P_CHECK(std::filesystem::is_directory(std::filesystem::path(clip_root) / d), DataError,
                 "{}: no dataset '{}' (it has: {})", clip_root, d, join(store.datasets(), ", "));
  std::vector<SplitWork> work;
  total = 0;
  for (const auto& d : datasets)
    for (const auto& s : options.splits) {
      SplitWork w{d, s, store.clip_ids(d, s)};
      total += static_cast<int64_t>(w.ids.size());
      work.push_back(std::move(w));
    }
  EGOM2P_CHECK(total > 0, DataError, "{}: no clips in splits {} of datasets {}", clip_root, join(options.splits, ", "),
               join(datasets, ", "));
  return work;
}

/// Encodes one chunk's clips with every tokenizer that has their modality and writes the chunk.
void tokenize_chunk(const ClipStore& store, const SplitWork& w, int64_t chunk, const std::vector<std::string>& ids,
                    const std::vector<TokenizerBinding>& bindings, const TokenizeOptions& options,
                    TokenDatabaseWriter& writer, TokenizeSummary& summary) {
  std::vector<Clip> clips;
  for (const auto& id : ids) clips.push_back(store.open(w.dataset, w.split, id));
  TokenChunkIndex index;
  index.ids = ids;
  index.rows.assign(ids.size(), std::vector<int32_t>(bindings.size(), -1));
  std::vector<std::vector<uint16_t>> tokens(bindings.size());
  for (size_t m = 0; m < bindings.size(); ++m) {
    std::vector<const Clip*> having;
    for (size_t c = 0; c < clips.size(); ++c)
      if (clips[c].has(bindings[m].info.name)) {
        index.rows[c][m] = static_cast<int32_t>(having.size());
        having.push_back(&clips[c]);
      }
    tokens[m] = encode_clips(bindings[m], having, options, summary.read_seconds[m], summary.encode_seconds[m]);
  }
  writer.write_chunk(w.dataset, w.split, chunk, index, tokens);
}

}  // namespace

TokenizeSummary tokenize_clip_store(const std::string& clip_root, const std::string& db,
                                    const std::vector<TokenizerBinding>& bindings, const TokenizeOptions& options) {
  EGOM2P_CHECK(!bindings.empty(), UsageError, "tokenize: no tokenizers configured");
  const auto t0 = std::chrono::steady_clock::now();
  const ClipStore store(clip_root);
  int64_t total = 0;
  const std::vector<SplitWork> work = plan_work(store, clip_root, options, total);
  const FolderLock lock(db, "tokenize");  // once the clips are known: no empty folder otherwise
  std::vector<TokenModalityInfo> infos;
  for (const auto& b : bindings) infos.push_back(b.info);
  TokenDatabaseWriter writer(db, infos, options.shard_clips, clip_root);

  ProgressBarOptions bar_options;
  bar_options.label = "tokenize";
  bar_options.unit = "clips";
  std::unique_ptr<ProgressBar> bar;
  if (options.progress) bar = std::make_unique<ProgressBar>(total, bar_options);
  TokenizeSummary summary;
  summary.tokens.assign(bindings.size(), 0);
  summary.read_seconds.assign(bindings.size(), 0.0);
  summary.encode_seconds.assign(bindings.size(), 0.0);
  const auto chunk_size = static_cast<size_t>(options.shard_clips);
  for (const SplitWork& w : work) {
    int64_t chunk = 0;
    for (size_t first = 0; first < w.ids.size(); first += chunk_size, ++chunk) {
      const std::vector<std::string> ids(
          w.ids.begin() + static_cast<std::ptrdiff_t>(first),
          w.ids.begin() + static_cast<std::ptrdiff_t>(std::min(first + chunk_size, w.ids.size())));
      if (writer.has_chunk(w.dataset, w.split, chunk, ids)) {
        ++summary.chunks_existing;
      } else {
        tokenize_chunk(store, w, chunk, ids, bindings, options, writer, summary);
        ++summary.chunks_written;
      }
      if (bar) bar->advance(static_cast<int64_t>(ids.size()));
      summary.clips += static_cast<int64_t>(ids.size());
    }
    writer.end_split(w.dataset, w.split, chunk);
  }
  writer.finish();
  if (bar) bar->finish();
  const TokenManifest& m = writer.manifest();
  for (const auto& d : m.datasets)
    for (const auto& s : d.splits)
      for (size_t k = 0; k < bindings.size(); ++k)
        summary.tokens[k] += s.clips_with[k] * m.modalities[k].layout.num_tokens();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace egom2p
