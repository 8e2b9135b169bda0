#include "framework/distributed/gradient_reducer.h"

#include "framework/runtime/error.h"

#include <ATen/ATen.h>

#include <algorithm>

namespace egom2p {

struct GradientReducer::Bucket {
  std::vector<at::Tensor> flat;  // one tensor: the bucket's gradients end to end
  size_t missing = 0;            // parameters whose gradient is not in yet
  std::unique_ptr<Collectives::Work> work;
};

std::vector<std::vector<size_t>> GradientReducer::assign_buckets(const std::vector<int64_t>& numels,
                                                                 int64_t bucket_elements) {
  std::vector<std::vector<size_t>> out;
  int64_t filled = 0;
  for (size_t i = 0; i < numels.size(); ++i) {
    if (out.empty() || filled >= bucket_elements) {
      out.emplace_back();
      filled = 0;
    }
    out.back().push_back(i);
    filled += numels[i];
  }
  return out;
}

GradientReducer::GradientReducer(std::vector<at::Tensor> parameters, double bucket_mb, bool overlap)
    : overlap_(overlap) {
  EGOM2P_CHECK(bucket_mb > 0, UsageError, "distributed.bucket_mb must be positive, got {}", bucket_mb);
  // Send order: the reverse of registration, the order in which backward finishes gradients.
  for (auto it = parameters.rbegin(); it != parameters.rend(); ++it)
    if (it->requires_grad()) params_.push_back(*it);
  EGOM2P_CHECK(!params_.empty(), UsageError, "gradient all-reduce: the model has no trainable parameters");
  for (const at::Tensor& p : params_)
    EGOM2P_CHECK(p.scalar_type() == params_[0].scalar_type() && p.device() == params_[0].device(), UsageError,
                 "gradient all-reduce: parameters of several dtypes or devices ({} on {} and {} on {})",
                 c10::toString(p.scalar_type()), p.device().str(), c10::toString(params_[0].scalar_type()),
                 params_[0].device().str());
  std::vector<int64_t> numels;
  for (const at::Tensor& p : params_) numels.push_back(p.numel());
  const auto elements = static_cast<int64_t>(bucket_mb * 1024 * 1024 / static_cast<double>(params_[0].element_size()));
  bucket_params_ = assign_buckets(numels, std::max<int64_t>(1, elements));
  bucket_of_.resize(params_.size());
  offset_of_.resize(params_.size());
  for (size_t b = 0; b < bucket_params_.size(); ++b) {
    auto bucket = std::make_unique<Bucket>();
    int64_t size = 0;
    for (size_t i : bucket_params_[b]) {
      bucket_of_[i] = b;
      offset_of_[i] = static_cast<size_t>(size);
      size += params_[i].numel();
    }
    bucket->flat.push_back(at::zeros({size}, params_[0].options().requires_grad(false)));
    buckets_.push_back(std::move(bucket));
  }
  if (overlap_)
    for (size_t i = 0; i < params_.size(); ++i)
      hooks_.push_back(params_[i].register_hook([this, i](const at::Tensor& grad) { on_gradient(i, grad); }));
}

GradientReducer::~GradientReducer() {
  for (size_t i = 0; i < hooks_.size(); ++i) params_[i].remove_hook(hooks_[i]);
}

void GradientReducer::begin_backward(bool last_micro) {
  std::lock_guard<std::mutex> lock(mutex_);
  sending_ = last_micro;
  if (!last_micro) return;
  next_launch_ = 0;
  filled_.assign(params_.size(), false);
  for (size_t b = 0; b < buckets_.size(); ++b) buckets_[b]->missing = bucket_params_[b].size();
}

void GradientReducer::on_gradient(size_t i, const at::Tensor& grad) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!sending_ || filled_[i]) return;
  // The gradient .grad will hold once accumulated: earlier micro-batches' part plus this one.
  const at::Tensor& before = params_[i].grad();
  Bucket& b = *buckets_[bucket_of_[i]];
  at::Tensor slot = b.flat[0].narrow(0, static_cast<int64_t>(offset_of_[i]), params_[i].numel());
  if (before.defined())
    slot.copy_((before + grad).reshape({-1}));
  else
    slot.copy_(grad.reshape({-1}));
  filled_[i] = true;
  if (--b.missing == 0) launch_ready();
}

void GradientReducer::launch_ready() {
  while (next_launch_ < buckets_.size() && buckets_[next_launch_]->missing == 0) launch(next_launch_++);
}

void GradientReducer::launch(size_t b) { buckets_[b]->work = collectives().all_reduce_sum_async(buckets_[b]->flat); }

void GradientReducer::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!overlap_ || filled_.size() != params_.size()) {  // no hooks ran: everything is sent now
    filled_.assign(params_.size(), false);
    next_launch_ = 0;
    for (size_t b = 0; b < buckets_.size(); ++b) buckets_[b]->missing = bucket_params_[b].size();
  }
  // Which parameters have a gradient on some rank: the others stay without one, as they would in
  // a single process over the global batch (AdamW skips them).
  at::Tensor has_grad = at::zeros({static_cast<int64_t>(params_.size())}, at::kFloat);
  for (size_t i = 0; i < params_.size(); ++i)
    if (filled_[i] || params_[i].grad().defined()) has_grad[static_cast<int64_t>(i)] = 1.0f;
  // The rest, in bucket order: gradients that came without a hook (no overlap, or a parameter
  // this backward did not reach) are copied now.
  for (size_t b = next_launch_; b < buckets_.size(); ++b) {
    for (size_t i : bucket_params_[b]) {
      if (filled_[i]) continue;
      at::Tensor slot = buckets_[b]->flat[0].narrow(0, static_cast<int64_t>(offset_of_[i]), params_[i].numel());
      const at::Tensor& g = params_[i].grad();
      if (g.defined())
        slot.copy_(g.reshape({-1}));
      else
        slot.zero_();
      filled_[i] = true;
    }
    buckets_[b]->missing = 0;
  }
  launch_ready();
  std::vector<at::Tensor> flags{has_grad};
  collectives().all_reduce_sum(flags);
  const double world = static_cast<double>(collectives().world_size());
  for (size_t b = 0; b < buckets_.size(); ++b) {
    buckets_[b]->work->wait();
    buckets_[b]->work.reset();
    buckets_[b]->flat[0].div_(world);
  }
  for (size_t i = 0; i < params_.size(); ++i) {
    at::Tensor& grad = params_[i].mutable_grad();
    if (flags[0][static_cast<int64_t>(i)].item<float>() == 0) {
      grad = at::Tensor();
      continue;
    }
    const at::Tensor mean = buckets_[bucket_of_[i]]
                                ->flat[0]
                                .narrow(0, static_cast<int64_t>(offset_of_[i]), params_[i].numel())
                                .view(params_[i].sizes());
    if (grad.defined())
      grad.copy_(mean);
    else
      grad = mean.clone();
  }
  sending_ = false;
  filled_.clear();
}

}  // namespace egom2p
