#include "models/modality_bases.h"

#include "models/cosmos_tokenizer.h"
#include "models/sequence_vqvae.h"
#include "models/sincos_posemb.h"
#include "models/torchscript_tokenizer.h"
#include "models/video_tokenizer.h"

#include "framework/clips/clip_store.h"
#include "framework/clips/stream_csv.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/stream_curator.h"
#include "framework/runtime/error.h"

#include <ATen/ATen.h>

#include <fmt/ranges.h>

#include <cmath>

namespace egom2p::models {

void VideoModalityBase::set_profile(Profile profile) {
  format_ = VideoFormat{};
  const int64_t side = profile == Profile::kTiny ? 64 : 256;
  format_.height = side;
  format_.width = side;
  tokenizer_ = VideoTokenizerConfig::for_profile(profile);
}

void VideoModalityBase::visit_config(ConfigVisitor& v) {
  format_.visit(v);
  v.section("tokenizer", tokenizer_);
  if (!v.reading()) return;
  const int64_t s = tokenizer_.spatial_compression;
  for (const int64_t side : {format_.height, format_.width}) {
    const int64_t padded = (side + 15) / 16 * 16;
    if (padded % s != 0)
      v.fail("tokenizer", fmt::format("spatial_compression {} does not divide the padded frame "
                                      "side {} (sides are padded to multiples of 16)",
                                      s, padded));
  }
}

SignalShape VideoModalityBase::signal() const {
  return {format_.num_frames, format_.fps, channels_, format_.height, format_.width};
}

TokenLayout VideoModalityBase::layout() const { return {tokenizer_.grid(format_), tokenizer_.codebook_size()}; }

at::Tensor VideoModalityBase::posemb(int64_t dim) const {
  const auto g = tokenizer_.grid(format_);
  return sincos_3d(g[0], g[1], g[2], dim);
}

std::shared_ptr<Tokenizer> VideoModalityBase::make_tokenizer() const {
  if (!tokenizer_.torchscript_encoder.empty()) {
    TorchScriptTokenizerOptions o;
    o.encoder_path = tokenizer_.torchscript_encoder;
    o.decoder_path = tokenizer_.torchscript_decoder;
    o.channels = channels_;
    o.frames = format_.num_frames;
    o.height = format_.height;
    o.width = format_.width;
    o.grid = tokenizer_.grid(format_);
    o.codebook_size = tokenizer_.codebook_size();
    return std::make_shared<TorchScriptTokenizer>(o);
  }
  VideoTokenizerOptions o;
  o.channels = channels_;
  o.frames = format_.num_frames;
  o.height = format_.height;
  o.width = format_.width;
  o.config = tokenizer_;
  if (tokenizer_.network == "cosmos") {
    auto cosmos = std::make_shared<CosmosTokenizer>(o);
    if (!tokenizer_.perceptual_network.empty())
      cosmos->set_feature_network(load_feature_network(tokenizer_.perceptual_network, format_.height, format_.width));
    return cosmos;
  }
  auto tokenizer = std::make_shared<VideoTokenizer>(o);
  if (!tokenizer_.perceptual_network.empty())
    tokenizer->set_feature_network(load_feature_network(tokenizer_.perceptual_network, format_.height, format_.width));
  return tokenizer;
}

void SequenceModalityBase::set_profile(Profile profile) {
  format_ = StreamFormat{};
  tokenizer_ = SequenceTokenizerConfig::for_profile(profile);
}

void SequenceModalityBase::visit_config(ConfigVisitor& v) {
  format_.visit(v);
  v.key("max_gap_s", max_gap_s_, "longest gap of a recorded stream that curation interpolates over").positive();
  v.section("tokenizer", tokenizer_);
  if (v.reading() && format_.num_frames % tokenizer_.patch_size != 0)
    v.fail("frames", fmt::format("{} samples are not a multiple of tokenizer.patch_size {}", format_.num_frames,
                                 tokenizer_.patch_size));
}

SignalShape SequenceModalityBase::signal() const { return {format_.num_frames, format_.fps, channels_, 0, 0}; }

TokenLayout SequenceModalityBase::layout() const { return {tokenizer_.grid(format_), tokenizer_.codebook_size}; }

at::Tensor SequenceModalityBase::posemb(int64_t dim) const { return sincos_1d(tokenizer_.grid(format_)[0], dim); }

std::vector<std::string> SequenceModalityBase::csv_columns() const {
  std::vector<std::string> names;
  for (int64_t c = 0; c < channels_; ++c) names.push_back("c" + std::to_string(c));
  return names;
}

ClipSignal SequenceModalityBase::read(const Clip& clip) const {
  const StreamTable table =
      read_stream_csv(clip.file(name()), csv_columns(), csv_has_valid(), static_cast<size_t>(format_.num_frames));
  const int64_t n = format_.num_frames;
  at::Tensor values = at::zeros({n, channels_}, at::kFloat);
  at::Tensor valid = at::ones({n}, at::kBool);
  auto v = values.accessor<float, 2>();
  auto ok = valid.accessor<bool, 1>();
  for (int64_t i = 0; i < n; ++i) {
    if (!table.valid.empty()) ok[i] = table.valid[static_cast<size_t>(i)];
    for (int64_t c = 0; c < channels_; ++c) {
      const double x = table.rows[static_cast<size_t>(i)][static_cast<size_t>(c)];
      v[i][c] = std::isfinite(x) ? static_cast<float>(x) : 0.0f;  // NaN only in invalid rows
    }
  }
  return {values, valid};
}

void SequenceModalityBase::write(ClipWriter& clip, const ClipSignal& signal) const {
  const int64_t n = format_.num_frames;
  const std::string where = clip.final_dir().string() + ": " + name();
  EGOM2P_CHECK(signal.values.defined() && signal.values.dim() == 2 && signal.values.size(0) == n &&
                   signal.values.size(1) == channels_,
               DataError, "{}: expected values [{}, {}], got {}", where, n, channels_,
               signal.values.defined() ? fmt::format("{}", fmt::join(signal.values.sizes(), ", ")) : "none");
  const at::Tensor values = signal.values.to(at::kFloat).contiguous();
  at::Tensor valid = signal.valid.defined() ? signal.valid.to(at::kBool).reshape({-1}) : at::ones({n}, at::kBool);
  EGOM2P_CHECK(valid.numel() == n, DataError, "{}: expected {} valid flags, got {}", where, n, valid.numel());
  StreamTable table;
  table.columns = csv_columns();
  auto v = values.accessor<float, 2>();
  auto ok = valid.accessor<bool, 1>();
  for (int64_t i = 0; i < n; ++i) {
    table.t.push_back(static_cast<double>(i) / format_.fps);
    std::vector<double> row;
    for (int64_t c = 0; c < channels_; ++c) row.push_back(decimal_of_float(v[i][c]));
    table.rows.push_back(row);
    if (csv_has_valid()) table.valid.push_back(ok[i]);
  }
  write_stream_csv(clip.add(name(), name() + ".csv", n, format_.fps), table);
}

namespace {
// A sample stream's clip window, linear between samples; a window with a hole is left out.
class ValueCurator final : public StreamCurator {
 public:
  ValueCurator(const SequenceModalityBase& modality, const ValueStream& stream, double max_gap_s)
      : modality_(modality), stream_(stream), max_gap_s_(max_gap_s) {}
  std::vector<double> times() const override { return stream_.t; }
  void write_clip(double start, const StreamCurator*, ClipWriter& clip) override {
    const ValueStream s = resample_values(stream_, modality_.clip_times(start), max_gap_s_);
    const auto n = static_cast<int64_t>(s.t.size()), c = static_cast<int64_t>(s.channels.size());
    at::Tensor values = at::empty({n, c}, at::kFloat);
    auto v = values.accessor<float, 2>();
    for (int64_t i = 0; i < n; ++i) {
      if (!s.valid[static_cast<size_t>(i)])
        throw WindowUnusable(
            fmt::format("no valid sample near t = {:.3f} s (gap over {} s)", s.t[static_cast<size_t>(i)], max_gap_s_));
      for (int64_t k = 0; k < c; ++k)
        v[i][k] = static_cast<float>(s.values[static_cast<size_t>(i)][static_cast<size_t>(k)]);
    }
    modality_.write(clip, {values, at::ones({n}, at::kBool)});
  }

 private:
  const SequenceModalityBase& modality_;
  const ValueStream& stream_;
  double max_gap_s_;
};
}  // namespace

std::map<std::string, double> SequenceModalityBase::metrics(const ClipSignal& pred, const ClipSignal& gt) const {
  EGOM2P_CHECK(pred.values.sizes() == gt.values.sizes() && gt.values.dim() == 3 && gt.values.size(2) == channels_,
               DataError, "{} metrics: expected [N, {}, {}] prediction and ground truth", name(), format_.num_frames,
               channels_);
  const at::Tensor valid = gt.valid.defined() ? gt.valid.to(at::kDouble).reshape({gt.values.size(0), -1, 1})
                                              : at::ones({gt.values.size(0), gt.values.size(1), 1}, at::kDouble);
  const at::Tensor frames = valid.sum({1, 2});
  EGOM2P_CHECK(frames.gt(0).all().item<bool>(), DataError, "{} metrics: a clip has no valid frame", name());
  const at::Tensor per_clip =
      ((pred.values.to(at::kDouble) - gt.values.to(at::kDouble)).pow(2) * valid).sum({1, 2}) / (frames * channels_);
  return {{"mse", per_clip.mean().item<double>()}, {"rmse", per_clip.sqrt().mean().item<double>()}};
}

std::vector<std::pair<std::string, ClipSignal>> SequenceModalityBase::baselines(const ClipSignal& gt) const {
  const at::Tensor valid = gt.valid.defined() ? gt.valid.to(at::kFloat).reshape({gt.values.size(0), -1, 1})
                                              : at::ones({gt.values.size(0), gt.values.size(1), 1});
  const at::Tensor mean = (gt.values * valid).sum(1, true) / valid.sum(1, true).clamp_min(1);
  return {{"per-clip mean", {mean.expand(gt.values.sizes()).contiguous(), gt.valid}}};
}

std::vector<double> SequenceModalityBase::clip_times(double start) const {
  return egom2p::clip_times(start, format_.num_frames, format_.fps);
}

std::unique_ptr<StreamCurator> SequenceModalityBase::curator(const CurationContext& c) const {
  const ValueStream* s = c.recording.find<ValueStream>(name(), "the " + name() + " modality");
  if (!s) return nullptr;
  EGOM2P_CHECK(static_cast<int64_t>(s->channels.size()) == channels_, DataError,
               "{}: stream '{}' has {} channels ({}), the {} modality reads {}", c.recording.path, name(),
               s->channels.size(), fmt::join(s->channels, ", "), name(), channels_);
  return std::make_unique<ValueCurator>(*this, *s, max_gap_s_);
}

std::shared_ptr<Tokenizer> SequenceModalityBase::make_tokenizer() const { return make_vqvae(); }

std::shared_ptr<SequenceVqVae> SequenceModalityBase::make_vqvae() const {
  SequenceVqVaeOptions o;
  o.channels = channels_;
  o.frames = format_.num_frames;
  o.config = tokenizer_;
  o.masked_loss = masked_reconstruction();
  o.coding = tokenizer_coding();
  return std::make_shared<SequenceVqVae>(o);
}

}  // namespace egom2p::models
