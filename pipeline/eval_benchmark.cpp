#include "pipeline/eval_benchmark.h"

#include "pipeline/pretrain_setup.h"

#include "framework/autocast_scope.h"
#include "framework/clip_signal.h"
#include "framework/clip_store.h"
#include "framework/config.h"
#include "framework/error.h"
#include "framework/log.h"
#include "framework/modality.h"
#include "framework/runtime.h"
#include "framework/text_util.h"
#include "framework/token_baselines.h"
#include "framework/token_store.h"
#include "framework/tokenizer.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

namespace egom2p::pipeline {
namespace fs = std::filesystem;

namespace {

constexpr const char* kPriorRow = "per-position code prior (training tokens)";

// The code priors of the token database the model was trained on (its training split), or
// none, with a warning, when that database cannot be read (e.g. only its manifest was kept).
std::unique_ptr<const TokenPriors> training_token_priors(const PretrainedModel& pm) {
  const auto& pre = pm.config->section<PretrainConfig>("pretrain");
  std::vector<TokenLayout> layouts;
  for (const TokenModalityInfo& info : pm.manifest.modalities) layouts.push_back(info.layout);
  try {
    const TokenDatabase db(pre.tokens, pre.train_split);
    return std::make_unique<const TokenPriors>(db, layouts);
  } catch (const Error& e) {
    log::warn("eval: no per-position prior row: {}", e.what());
    return nullptr;
  }
}

}  // namespace

void EvalConfig::visit(ConfigVisitor& v) {
  v.key("checkpoint", checkpoint, "pretraining run folder (egom2p train's out: config.yaml + model.pt)");
  v.key("clips", clips, "clip store to evaluate on; empty = the token database's source");
  v.key("split", split, "clip-store split");
  v.key("tasks", tasks, "conditions->target, e.g. rgb->cam, rgb,depth->gaze").non_empty();
  v.key("max_clips", max_clips, "clips per task, spread evenly over the datasets").positive();
  v.key("batch", batch, "clips decoded together").positive();
  v.key("steps", steps, "decoding steps; 0 = 1 for sequences, 6 for video").at_least(0);
  v.key("schedule", schedule, "tokens per step: linear | cosine").one_of({"linear", "cosine"});
  v.key("cfg", cfg, "classifier-free guidance w (1 = none)");
  v.key("target_cfg", target_cfg,
        "guidance per target modality instead of cfg, as modality=w (e.g. [cam=3.0]); a chained task's steps "
        "on the way use the final target's");
  v.key("target_steps", target_steps,
        "decoding steps per target modality instead of steps, as modality=n (e.g. [cam=3, gaze=5]: the official "
        "eval scripts')");
  v.key("sampling", sampling,
        "egom2p: this project's draws; official: the official sampler's (per-step reseeded torch generator, its "
        "top-p and step order), one decode per clip, which with precision fp32 gives the official tokens")
      .one_of({"egom2p", "official"});
  if (v.reading())
    for (const std::string& entry : target_steps) {
      std::string name;
      double n = 0;
      if (!parse_named_number(entry, name, n) || n < 1 || n != std::floor(n))
        v.fail("target_steps", fmt::format("'{}': expected modality=n with a whole n >= 1, e.g. cam=3", entry));
    }
  if (v.reading())
    for (const std::string& entry : target_cfg) {
      std::string name;
      double w = 0;
      if (!parse_named_number(entry, name, w))
        v.fail("target_cfg", fmt::format("'{}': expected modality=w, e.g. cam=3.0", entry));
    }
  v.key("temperature", temperature, "sampling temperature (0 = argmax)").at_least(0);
  v.key("top_p", top_p, "nucleus sampling mass (1 = off)").positive();
  v.key("top_k", top_k, "keep the k most likely codes (0 = off)").at_least(0);
  v.key("sequence_samples", sequence_samples,
        "decodes per clip of a sequence target (gaze, cam), scored by their mean: the estimate squared errors "
        "reward; 1 = a single decode")
      .positive();
  v.key("video_samples", video_samples, "likewise for a video target (rgb, depth)").positive();
  v.key("sample_temperature", sample_temperature,
        "temperature of the draws averaged when *_samples > 1, without top-p / top-k: a mean over the model's "
        "distribution needs its tails (a single decode uses temperature, top_p, top_k)")
      .positive();
  v.key("via_samples", via_samples,
        "decodes per clip of the modalities on the way of a chained task (rgb->depth->gaze), each shared by "
        "*_samples / via_samples draws of the target; 1 = one decode as a single prediction makes (temperature, "
        "top_p); *_samples = each draw its own chain, at sample_temperature (a video on the way: that many "
        "multi-step decodes)")
      .positive();
  v.key("precision", precision,
        "the model's matmuls while decoding: bf16 (autocast, as pretraining runs them) | fp32; tokenizers encode in "
        "their own encode_precision")
      .one_of({"bf16", "fp32"});
  v.key("unconditional", unconditional, "report the unconditional model (conditioning masked out)");
  v.key("other_conditions", other_conditions,
        "report the model decoding each clip from another recording's conditions (a control: a model that reads "
        "its conditions does worse given the wrong ones; one that does as well gains only from being conditioned)");
  v.key("tokenizer_reference", tokenizer_reference, "report the tokenizer's reconstruction of the ground truth");
  v.key("token_prior", token_prior,
        "report the target_ce of the per-position code prior of the model's training tokens: a model below it "
        "reads its conditions; one below only the unconditional row may not");
  v.key("sweep_steps", sweep_steps, "extra model rows: decoding steps (with each sweep_cfg)").positive();
  v.key("sweep_cfg", sweep_cfg, "extra model rows: guidance weights (with each sweep_steps)");
  v.key("out", out, "report folder; empty = <checkpoint>/eval-<split>");
  v.key("metric_networks", metric_networks,
        "TorchScript networks of learned metrics as metric=path (rgb targets: fvd, lpips), e.g. [fvd=i3d.pt]");
  if (v.reading())
    for (const std::string& entry : metric_networks) {
      std::string name, path;
      if (!split_named_value(entry, name, path))
        v.fail("metric_networks", fmt::format("'{}': expected metric=path, e.g. fvd=i3d.pt", entry));
    }
}

MetricNetworks EvalConfig::networks() const {
  MetricNetworks out;
  for (const std::string& entry : metric_networks) {
    std::string name, path;
    if (split_named_value(entry, name, path)) out[name] = path;  // visit() refused the others
  }
  return out;
}
EGOM2P_REGISTER_CONFIG_SECTION(EvalConfig, "eval", "benchmark evaluation of a pretrained model (design.md §11)");

double EvalConfig::cfg_for(const std::string& target) const {
  for (const std::string& entry : target_cfg) {
    std::string name;
    double w = 0;
    if (parse_named_number(entry, name, w) && name == target) return w;
  }
  return cfg;
}

int64_t EvalConfig::steps_for(const std::string& target) const {
  for (const std::string& entry : target_steps) {
    std::string name;
    double n = 0;
    if (parse_named_number(entry, name, n) && name == target) return static_cast<int64_t>(n);
  }
  return steps;
}

EvalTask parse_eval_task(const std::string& spec) {
  std::vector<std::string> parts;
  for (size_t from = 0;;) {
    const size_t arrow = spec.find("->", from);
    parts.push_back(trim(spec.substr(from, arrow == std::string::npos ? std::string::npos : arrow - from)));
    if (arrow == std::string::npos) break;
    from = arrow + 2;
  }
  EGOM2P_CHECK(
      parts.size() >= 2 && std::none_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); }),
      UsageError,
      "eval task '{}': expected conditions->target (e.g. rgb->cam) or conditions->via->target "
      "(e.g. rgb->cam->gaze)",
      spec);
  EvalTask t;
  t.name = spec;
  t.target = parts.back();
  for (const std::string& c : split_string(parts.front(), ','))
    if (!trim(c).empty()) t.conditions.push_back(trim(c));
  EGOM2P_CHECK(!t.conditions.empty(), UsageError, "eval task '{}': no conditioning modality", spec);
  t.via.assign(parts.begin() + 1, parts.end() - 1);
  std::vector<std::string> seen = t.conditions;
  for (const auto& v : t.via) {
    EGOM2P_CHECK(v.find(',') == std::string::npos, UsageError,
                 "eval task '{}': '{}': one modality per step between the arrows", spec, v);
    seen.push_back(v);
  }
  for (const auto& c : seen)
    EGOM2P_CHECK(c != t.target, UsageError, "eval task '{}': {} is both a condition and the target", spec, c);
  for (size_t i = 0; i < seen.size(); ++i)
    for (size_t j = i + 1; j < seen.size(); ++j)
      EGOM2P_CHECK(seen[i] != seen[j], UsageError, "eval task '{}': {} appears twice", spec, seen[i]);
  return t;
}

namespace {
using Clock = std::chrono::steady_clock;

struct ClipRef {
  std::string dataset, id;
};

/// Up to `max` clips of `split` that have every needed modality: the quota spread evenly over
/// the datasets, each dataset's share evenly spaced over its clips (neighbouring clips overlap).
std::vector<ClipRef> pick_clips(const ClipStore& store, const std::string& split, const std::vector<std::string>& needs,
                                int64_t max) {
  std::vector<std::pair<std::string, std::vector<std::string>>> candidates;
  for (const std::string& ds : store.datasets()) {
    std::vector<std::string> ids;
    if (!fs::is_directory(store.root() / ds / split)) continue;
    for (const std::string& id : store.clip_ids(ds, split)) {
      const Clip clip = store.open(ds, split, id);
      bool all = true;
      for (const auto& m : needs) all = all && clip.has(m);
      if (all) ids.push_back(id);
    }
    if (!ids.empty()) candidates.emplace_back(ds, std::move(ids));
  }
  std::vector<int64_t> quota(candidates.size(), 0);
  for (int64_t given = 0, progress = 1; given < max && progress;) {  // round robin up to each size
    progress = 0;
    for (size_t d = 0; d < candidates.size() && given < max; ++d)
      if (quota[d] < static_cast<int64_t>(candidates[d].second.size())) ++quota[d], ++given, progress = 1;
  }
  std::vector<ClipRef> out;
  for (size_t d = 0; d < candidates.size(); ++d) {
    const int64_t n = static_cast<int64_t>(candidates[d].second.size());
    for (int64_t i = 0; i < quota[d]; ++i)
      out.push_back({candidates[d].first, candidates[d].second[static_cast<size_t>(i * n / quota[d])]});
  }
  return out;
}

std::string method_name(int64_t steps, double cfg, int64_t samples) {
  return samples > 1 ? fmt::format("EgoM2P (steps {}, cfg {:g}, mean of {})", steps, cfg, samples)
                     : fmt::format("EgoM2P (steps {}, cfg {:g})", steps, cfg);
}
}  // namespace

std::vector<EvalTaskResult> run_benchmark(const EvalConfig& c, const PretrainedModel& pm, uint64_t seed) {
  torch::NoGradGuard no_grad;
  const std::string clips_root = c.clips.empty() ? pm.manifest.source : c.clips;
  EGOM2P_CHECK(!clips_root.empty() && fs::is_directory(clips_root), IoError,
               "{}: no clip store (eval.clips; the token database names '{}')", clips_root, pm.manifest.source);
  const ClipStore store(clips_root);
  const MetricNetworks networks = c.networks();  // the learned metrics, added to every row of a target that has them
  for (const auto& kv : networks) {
    std::set<std::string> known;
    for (const std::string& spec : c.tasks)
      for (const std::string& m : pm.modality(pm.modality_index(parse_eval_task(spec).target)).metric_networks())
        known.insert(m);
    EGOM2P_CHECK(known.count(kv.first), UsageError,
                 "eval.metric_networks: no task's target has the metric '{}' (they have: {})", kv.first,
                 known.empty() ? "none" : join(std::vector<std::string>(known.begin(), known.end()), ", "));
  }
  const c10::Device device = pm.model->parameters().front().device();
  models::Generator generator(pm.model);
  const std::unique_ptr<const TokenPriors> priors = c.token_prior ? training_token_priors(pm) : nullptr;
  std::vector<EvalTaskResult> results;
  for (const std::string& spec : c.tasks) {
    EvalTaskResult r;
    r.task = parse_eval_task(spec);
    const int64_t target = pm.modality_index(r.task.target);
    std::vector<int64_t> conds;
    for (const auto& name : r.task.conditions) conds.push_back(pm.modality_index(name));
    std::vector<std::string> needs = r.task.conditions;
    needs.push_back(r.task.target);
    const std::vector<ClipRef> picked = pick_clips(store, c.split, needs, c.max_clips);
    EGOM2P_CHECK(!picked.empty(), DataError, "{}: no clips of split '{}' have {} (eval task {})", clips_root, c.split,
                 join(needs, ", "), spec);
    r.clips = static_cast<int64_t>(picked.size());
    r.clip_store = clips_root;
    const Modality& tm = pm.modality(target);
    // Decodes averaged per clip; checked before any clip is read or tokenized.
    const int64_t samples = tm.kind() == ModalityKind::kSequence ? c.sequence_samples : c.video_samples;
    const int64_t via_samples = r.task.via.empty() ? 1 : c.via_samples;
    EGOM2P_CHECK(samples % via_samples == 0, UsageError,
                 "eval.via_samples {} does not divide the {} draws of task {} ({}_samples): expected a divisor",
                 via_samples, samples, spec, tm.kind() == ModalityKind::kSequence ? "sequence" : "video");
    const auto score = [&](const ClipSignal& pred, const ClipSignal& gt) {
      std::map<std::string, double> m = tm.metrics(pred, gt);
      for (const auto& [k, v] : tm.network_metrics(pred, gt, networks)) m[k] = v;
      return m;
    };
    // The modality's metrics clip by clip, for the paired comparison between rows.
    const auto score_clips = [&](const ClipSignal& pred, const ClipSignal& gt) {
      std::map<std::string, std::vector<double>> per_clip;
      for (int64_t i = 0; i < pred.values.size(0); ++i)
        for (const auto& [k, v] : tm.metrics(slice_signals(pred, i, 1), slice_signals(gt, i, 1)))
          per_clip[k].push_back(v);
      return per_clip;
    };
    // Ground truth and conditions, read once.
    std::vector<ClipSignal> gt_list;
    std::vector<std::vector<ClipSignal>> cond_list(conds.size());
    std::vector<std::string> recordings;  // dataset/recording of each clip, for the control's partners
    for (const ClipRef& ref : picked) {
      const Clip clip = store.open(ref.dataset, c.split, ref.id);
      recordings.push_back(ref.dataset + "/" + clip.meta().source_recording);
      gt_list.push_back(tm.read(clip));
      for (size_t k = 0; k < conds.size(); ++k) cond_list[k].push_back(pm.modality(conds[k]).read(clip));
    }
    const ClipSignal gt = stack_signals(gt_list);
    std::vector<ClipSignal> cond_signals;
    for (const auto& l : cond_list) cond_signals.push_back(stack_signals(l));
    log::info("eval {}: {} clips of {}/{}", spec, r.clips, clips_root, c.split);

    // Decoding settings: the configured one, then the sweep's; steps capped at the target's
    // token count, so that two settings that decode alike are one row.
    const int64_t num_target_tokens = pm.model->modalities()[static_cast<size_t>(target)].posemb.size(0);
    std::vector<std::pair<int64_t, double>> settings;
    auto add_setting = [&](int64_t steps, double cfg) {
      const auto s = std::make_pair(std::min(steps, num_target_tokens), cfg);
      if (std::find(settings.begin(), settings.end(), s) == settings.end()) settings.push_back(s);
    };
    const double target_cfg = c.cfg_for(r.task.target);
    add_setting(pm.decoding_steps(target, c.steps_for(r.task.target)), target_cfg);
    const std::vector<int64_t> sweep_steps =
        c.sweep_steps.empty() ? std::vector<int64_t>{settings.front().first} : c.sweep_steps;
    const std::vector<double> sweep_cfg = c.sweep_cfg.empty() ? std::vector<double>{target_cfg} : c.sweep_cfg;
    for (const int64_t steps : sweep_steps)
      for (const double cfg : sweep_cfg) add_setting(steps, cfg);

    // Every clip batch is tokenized once: its conditions and the target's ground truth, shared by
    // every decoding setting, target_ce and the ceiling. A model row's time still includes the
    // conditions' tokenization (what a user pays per clip), a ceiling row's the ground truth's.
    struct ClipBatch {
      int64_t start = 0, n = 0;
      std::vector<models::ClipTokens> conditions;  // the conditions' tokens, per clip
      std::vector<models::ClipTokens> none;        // no tokens, per clip (the unconditional pass)
      at::Tensor truth;                            // [n, tokens] the target's ground-truth tokens
    };
    std::vector<ClipBatch> batches;
    double condition_s = 0, truth_s = 0;
    for (int64_t start = 0; start < r.clips; start += c.batch) {
      ClipBatch b;
      b.start = start, b.n = std::min(c.batch, r.clips - start);
      b.none.assign(static_cast<size_t>(b.n), models::ClipTokens(static_cast<size_t>(pm.num_modalities())));
      b.conditions = b.none;
      auto t0 = Clock::now();
      for (size_t k = 0; k < conds.size(); ++k) {
        const at::Tensor tokens = pm.encode_clips(conds[k], slice_signals(cond_signals[k], start, b.n));
        for (int64_t i = 0; i < b.n; ++i)
          b.conditions[static_cast<size_t>(i)][static_cast<size_t>(conds[k])] = tokens[i];
      }
      condition_s += seconds_since(t0);
      t0 = Clock::now();
      b.truth = pm.encode_clips(target, slice_signals(gt, start, b.n));
      truth_s += seconds_since(t0);
      batches.push_back(std::move(b));
    }
    // The control: each clip's conditions are those of a clip of another recording.
    const std::vector<int64_t> partner =
        c.other_conditions && !conds.empty() ? partners_of_other_groups(recordings) : std::vector<int64_t>{};
    std::vector<std::vector<models::ClipTokens>> other_conditions;  // per batch
    if (!partner.empty()) {
      std::vector<const models::ClipTokens*> own;
      for (const ClipBatch& b : batches)
        for (const models::ClipTokens& t : b.conditions) own.push_back(&t);
      for (const ClipBatch& b : batches) {
        other_conditions.emplace_back();
        for (int64_t i = b.start; i < b.start + b.n; ++i)
          other_conditions.back().push_back(*own[static_cast<size_t>(partner[static_cast<size_t>(i)])]);
      }
    }
    const double per_clip = 1.0 / static_cast<double>(r.clips);
    enum class Given { kOwn, kNone, kOther };  // the conditions a decode sees
    auto conditions_of = [&](size_t batch, Given given) -> const std::vector<models::ClipTokens>& {
      return given == Given::kOwn    ? batches[batch].conditions
             : given == Given::kNone ? batches[batch].none
                                     : other_conditions[batch];
    };
    // Decodes the target for every clip batch: given the clips' own tokenized conditions, none,
    // or the partners', `samples` draws per clip, scored by their mean.
    const bool bf16 = c.precision == "bf16";
    // `through_via`: a chained task decodes its way first; false decodes the target directly.
    auto predict = [&](int64_t steps, double cfg, Given given, bool through_via = true) {
      const bool conditioned = given != Given::kNone;
      models::GenerationOptions o;
      o.steps = steps;
      o.schedule = c.schedule, o.cfg = conditioned ? cfg : 1.0, o.temperature = c.temperature, o.top_p = c.top_p;
      o.top_k = c.top_k, o.sampling = c.sampling;
      // One decode on the way is a single prediction's; several are draws, averaged over.
      const models::GenerationOptions single = o;
      if (samples > 1) o = models::averaged_draw_options(o, c.sample_temperature);
      const models::GenerationOptions& way = via_samples > 1 ? o : single;
      std::vector<at::Tensor> out;
      const auto t0 = Clock::now();
      for (size_t k = 0; k < batches.size(); ++k) {
        const ClipBatch& b = batches[k];
        // Seeded per batch, so a row's draws for a clip do not depend on the rows before it; seed
        // 0 gives each batch its first clip's index, as before the seed was read.
        o.seed = seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(b.start);
        if (c.sampling == "official") o.seed = seed;  // the official scripts decode every clip with one seed
        at::Tensor codes;
        {
          AutocastScope autocast(bf16);
          codes = generator.generate_samples(
              conditions_of(k, given), target, o, samples,
              pm.chain_steps(through_via ? r.task.via : std::vector<std::string>{}, way, c.steps),
              through_via ? via_samples : 1);
        }
        const at::Tensor decoded = pm.tokenizer(target).decode(codes.flatten(0, 1).to(device)).to(at::kFloat).cpu();
        out.push_back(decoded.unflatten(0, {samples, b.n}).mean(0));
      }
      const double dt = seconds_since(t0) + (conditioned ? condition_s : 0.0);
      return std::make_pair(ClipSignal{at::cat(out), gt.valid, gt.range}, dt * per_clip);
    };
    // Teacher-forced cross-entropy of the ground-truth tokens, with the conditions, without them
    // or with the partners': whether the model reads its conditions at all, whatever the decoding does.
    auto target_ce = [&](Given given) {
      AutocastScope autocast(bf16);
      double sum = 0;
      for (size_t k = 0; k < batches.size(); ++k)
        sum += generator.target_cross_entropy(conditions_of(k, given), target, batches[k].truth.cpu(),
                                              given == Given::kNone) *
               static_cast<double>(batches[k].n);
      return sum * per_clip;
    };
    for (const auto& [steps, cfg] : settings) {
      const auto [pred, dt] = predict(steps, cfg, Given::kOwn);
      r.rows.push_back({method_name(steps, cfg, samples), score(pred, gt), dt, score_clips(pred, gt)});
      if (r.rows.size() == 1) r.rows.back().metrics["target_ce"] = target_ce(Given::kOwn);
    }
    if (c.unconditional) {
      const auto with_draws = [&](const std::string& name) {
        return samples > 1 ? fmt::format("{} (mean of {})", name, samples) : name;
      };
      const auto [pred, dt] = predict(settings.front().first, 1.0, Given::kNone);
      r.rows.push_back({with_draws("EgoM2P unconditional"), score(pred, gt), dt, score_clips(pred, gt)});
      r.rows.back().metrics["target_ce"] = target_ce(Given::kNone);
      // A chain's unconditional row decodes its way unconditionally too; the model's direct
      // unconditional prediction of the target is the other yardstick, and can be the stronger.
      if (!r.task.via.empty()) {
        const auto [direct, direct_dt] = predict(settings.front().first, 1.0, Given::kNone, false);
        r.rows.push_back({with_draws(fmt::format("EgoM2P unconditional, {} directly", r.task.target)),
                          score(direct, gt), direct_dt, score_clips(direct, gt)});
      }
    }
    if (!partner.empty()) {  // the first row's decoding, from the partners' conditions
      // "another clip's" where some partner had to come from the same recording (one in the split).
      bool partners_elsewhere = true;
      for (size_t i = 0; i < partner.size(); ++i)
        partners_elsewhere = partners_elsewhere && recordings[static_cast<size_t>(partner[i])] != recordings[i];
      const auto& [steps, cfg] = settings.front();
      const auto [pred, dt] = predict(steps, cfg, Given::kOther);
      r.rows.push_back({fmt::format("{}, another {}'s {}", method_name(steps, cfg, samples),
                                    partners_elsewhere ? "recording" : "clip", join(r.task.conditions, "+")),
                        score(pred, gt), dt, score_clips(pred, gt)});
      r.rows.back().metrics["target_ce"] = target_ce(Given::kOther);
    }
    if (priors) {
      std::vector<at::Tensor> truth;
      for (const ClipBatch& b : batches) truth.push_back(b.truth.cpu());
      const double ce = priors->cross_entropy(static_cast<size_t>(target), at::cat(truth)).per_position;
      if (std::isfinite(ce)) r.rows.push_back({kPriorRow, {{"target_ce", ce}}, -1, {}});
    }
    for (const auto& [name, pred] : tm.baselines(gt)) {
      ClipSignal p = pred;
      if (!p.range.defined()) p.range = gt.range;
      r.rows.push_back({name, score(p, gt), -1, score_clips(p, gt)});
    }
    if (c.tokenizer_reference) {
      const auto t0 = Clock::now();
      std::vector<at::Tensor> out;
      for (const ClipBatch& b : batches)
        out.push_back(pm.tokenizer(target).decode(b.truth.to(device)).to(at::kFloat).cpu());
      const double dt = (seconds_since(t0) + truth_s) * per_clip;
      const ClipSignal pred{at::cat(out), gt.valid, gt.range};
      r.rows.push_back({"tokenizer (ground-truth tokens, the ceiling)", score(pred, gt), dt, score_clips(pred, gt)});
    }
    results.push_back(std::move(r));
  }
  return results;
}

std::map<std::string, std::map<std::string, PairedDifference>> paired_against_first(const EvalTaskResult& r) {
  std::map<std::string, std::map<std::string, PairedDifference>> out;
  if (r.rows.empty()) return out;
  const auto& first = r.rows.front().per_clip;
  for (size_t i = 1; i < r.rows.size(); ++i)
    for (const auto& [k, values] : r.rows[i].per_clip) {
      const auto it = first.find(k);
      if (it != first.end() && it->second.size() == values.size() && !values.empty())
        out[r.rows[i].method][k] = paired_difference(it->second, values);
    }
  return out;
}

namespace {
std::vector<std::string> metric_columns(const EvalTaskResult& r) {
  std::vector<std::string> cols;
  for (const auto& row : r.rows)
    for (const auto& [k, v] : row.metrics)
      if (std::find(cols.begin(), cols.end(), k) == cols.end()) cols.push_back(k);
  return cols;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (static_cast<unsigned char>(ch) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<int>(ch));
      continue;
    }
    out += ch;
  }
  return out + "\"";
}

std::string json_number(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "null"; }
}  // namespace

std::string format_eval_tables(const std::vector<EvalTaskResult>& results) {
  std::string out;
  for (const auto& r : results) {
    const auto cols = metric_columns(r);
    out += fmt::format("### {} ({} clips)\n\n| method |", r.task.name, r.clips);
    for (const auto& k : cols) out += " " + k + " |";
    out += " s / clip |\n|---|";
    for (size_t i = 0; i <= cols.size(); ++i) out += "---:|";
    out += "\n";
    for (const auto& row : r.rows) {
      out += "| " + row.method + " |";
      for (const auto& k : cols) {
        auto it = row.metrics.find(k);
        out += it == row.metrics.end() ? " - |" : fmt::format(" {:.4g} |", it->second);
      }
      out += row.seconds_per_clip < 0 ? " - |\n" : fmt::format(" {:.3f} |\n", row.seconds_per_clip);
    }
    out += "\n";
    // Whether the differences to the first row are more than the spread between clips.
    const auto paired = paired_against_first(r);
    if (paired.empty()) continue;
    std::vector<std::string> keys;
    for (const auto& k : cols)
      for (const auto& [method, diffs] : paired)
        if (diffs.count(k) && std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
    out += fmt::format(
        "Paired with {} on the same clips: the mean of (row - it) per clip, +- a 95 % interval; "
        "`*` where the interval excludes 0.\n\n| method |",
        r.rows.front().method);
    for (const auto& k : keys) out += " " + k + " |";
    out += "\n|---|";
    for (size_t i = 0; i < keys.size(); ++i) out += "---:|";
    out += "\n";
    for (const auto& row : r.rows) {
      const auto it = paired.find(row.method);
      if (it == paired.end()) continue;
      out += "| " + row.method + " |";
      for (const auto& k : keys) {
        const auto d = it->second.find(k);
        out += d == it->second.end() ? " - |"
                                     : fmt::format(" {:+.4g} +- {:.2g}{} |", d->second.mean, d->second.half_width,
                                                   d->second.significant() ? " *" : "");
      }
      out += "\n";
    }
    out += "\n";
  }
  return out;
}

std::string eval_results_json(const std::vector<EvalTaskResult>& results, const EvalConfig& c, uint64_t seed) {
  std::string out = fmt::format(
      "{{\n  \"checkpoint\": {},\n  \"split\": {},\n  \"decoding\": {{\"steps\": {}, \"schedule\": {}, \"cfg\": {}, "
      "\"temperature\": {}, \"top_p\": {}, \"top_k\": {}, "
      "\"sequence_samples\": {}, \"video_samples\": {}, \"sample_temperature\": {}, \"via_samples\": {}, "
      "\"precision\": {}, \"sampling\": {}, \"seed\": {}}},\n  \"tasks\": [",
      json_string(c.checkpoint), json_string(c.split), c.steps, json_string(c.schedule), json_number(c.cfg),
      json_number(c.temperature), json_number(c.top_p), c.top_k, c.sequence_samples, c.video_samples,
      json_number(c.sample_temperature), c.via_samples, json_string(c.precision), json_string(c.sampling), seed);
  for (size_t t = 0; t < results.size(); ++t) {
    const auto& r = results[t];
    const auto paired = paired_against_first(r);
    out += fmt::format("{}\n    {{\"task\": {}, \"clip_store\": {}, \"clips\": {}, \"rows\": [", t ? "," : "",
                       json_string(r.task.name), json_string(r.clip_store), r.clips);
    for (size_t i = 0; i < r.rows.size(); ++i) {
      const auto& row = r.rows[i];
      out +=
          fmt::format("{}\n      {{\"method\": {}, \"seconds_per_clip\": {}, \"metrics\": {{", i ? "," : "",
                      json_string(row.method), row.seconds_per_clip < 0 ? "null" : json_number(row.seconds_per_clip));
      bool first = true;
      for (const auto& [k, v] : row.metrics) {
        out += fmt::format("{}{}: {}", first ? "" : ", ", json_string(k), json_number(v));
        first = false;
      }
      out += "}";
      if (const auto p = paired.find(row.method); p != paired.end()) {
        out += ", \"minus_first\": {";
        first = true;
        for (const auto& [k, d] : p->second) {
          out += fmt::format("{}{}: {{\"mean\": {}, \"ci95\": {}}}", first ? "" : ", ", json_string(k),
                             json_number(d.mean), json_number(d.half_width));
          first = false;
        }
        out += "}";
      }
      out += "}";
    }
    out += "\n    ]}";
  }
  return out + "\n  ]\n}\n";
}

std::string eval_results_csv(const std::vector<EvalTaskResult>& results) {
  std::string out = "task,clips,method,metric,value\n";
  auto cell = [](const std::string& s) { return s.find(',') == std::string::npos ? s : "\"" + s + "\""; };
  for (const auto& r : results) {
    const auto paired = paired_against_first(r);
    for (const auto& row : r.rows) {
      for (const auto& [k, v] : row.metrics)
        out += fmt::format("{},{},{},{},{:.6g}\n", r.task.name, r.clips, cell(row.method), k, v);
      if (const auto p = paired.find(row.method); p != paired.end())
        for (const auto& [k, d] : p->second)
          out += fmt::format("{0},{1},{2},{3}_minus_first,{4:.6g}\n{0},{1},{2},{3}_minus_first_ci95,{5:.6g}\n",
                             r.task.name, r.clips, cell(row.method), k, d.mean, d.half_width);
      if (row.seconds_per_clip >= 0)
        out += fmt::format("{},{},{},seconds_per_clip,{:.6g}\n", r.task.name, r.clips, cell(row.method),
                           row.seconds_per_clip);
    }
  }
  return out;
}

}  // namespace egom2p::pipeline
