#include "models/cosine_quantizer.h"

#include "framework/distributed/collectives.h"
#include "framework/runtime/error.h"

#include <torch/torch.h>

#include <cmath>

namespace egom2p::models {
namespace {
at::Tensor l2n(const at::Tensor& x) {
  return torch::nn::functional::normalize(x, torch::nn::functional::NormalizeFuncOptions().dim(-1).eps(1e-12));
}
}  // namespace

CosineQuantizerImpl::CosineQuantizerImpl(const CosineQuantizerOptions& o) : options_(o) {
  EGOM2P_CHECK(o.codebook_size >= 2 && o.dim >= 1, UsageError, "quantizer: codebook {} x {} is too small",
               o.codebook_size, o.dim);
  EGOM2P_CHECK(o.decay > 0 && o.decay < 1, UsageError, "quantizer: decay must be in (0, 1), got {}", o.decay);
  embed_ = register_buffer("embed", l2n(torch::randn({o.codebook_size, o.dim})));
  // Usage starts at 0, so after the first training step every code is "dead" and is re-seeded
  // from the data: a data-driven initialization without a k-means pass.
  cluster_size_ = register_buffer("cluster_size", torch::zeros({o.codebook_size}));
}

at::Tensor CosineQuantizerImpl::assign(const at::Tensor& z) const {
  EGOM2P_CHECK(z.size(-1) == options_.dim, DataError, "quantizer: latent dim {} != codebook dim {}", z.size(-1),
               options_.dim);
  const at::Tensor flat = l2n(z.reshape({-1, options_.dim}).to(torch::kFloat));
  return flat.matmul(l2n(embed_).t()).argmax(-1).reshape(z.sizes().slice(0, z.dim() - 1));
}

at::Tensor CosineQuantizerImpl::lookup(const at::Tensor& indices) const {
  return torch::nn::functional::embedding(indices, options_.raw_codes ? embed_ : l2n(embed_));
}

void CosineQuantizerImpl::ema_update(const at::Tensor& flat, const at::Tensor& idx) {
  const double d = options_.decay;
  const at::Tensor onehot = torch::one_hot(idx, options_.codebook_size).to(flat.scalar_type());  // [N, K]
  // n_k and the sum of the latents assigned to k, over the global batch (every rank's share).
  std::vector<at::Tensor> stats{onehot.sum(0), onehot.t().matmul(flat)};
  collectives().all_reduce_sum(stats);
  const at::Tensor& bins = stats[0];
  cluster_size_.mul_(d).add_(bins, 1 - d);
  const at::Tensor used = bins > 0;
  // m_k = l2n(sum of z assigned to k / n_k); E_k <- d E_k + (1 - d) m_k for used codes only.
  const at::Tensor mean = stats[1] / bins.clamp_min(1).unsqueeze(1);
  const at::Tensor target = l2n(mean);
  const at::Tensor updated = embed_ * d + target * (1 - d);
  embed_.copy_(torch::where(used.unsqueeze(1), updated, embed_));
}

int64_t CosineQuantizerImpl::replace_dead(const at::Tensor& flat, int64_t batch) {
  // cluster_size_ is the same on every rank (its update is all-reduced), so all ranks agree on n.
  const at::Tensor dead = cluster_size_ < options_.dead_threshold;
  const int64_t n = dead.sum().item<int64_t>();
  if (n == 0 || flat.size(0) == 0) return 0;
  // Candidates: the latents of the global batch in its own order, so that W ranks pick exactly
  // what one process with the whole batch picks; rank 0 draws and the others take its draw.
  const at::Tensor pool = gather_global_batch(flat.view({batch, -1, options_.dim})).view({-1, options_.dim});
  std::vector<at::Tensor> pick{
      torch::randint(pool.size(0), {n}, torch::TensorOptions().dtype(torch::kLong).device(flat.device()))};
  collectives().broadcast(pick, 0);
  const at::Tensor which = dead.nonzero().squeeze(1);
  embed_.index_copy_(0, which, pool.index_select(0, pick[0]));
  cluster_size_.index_fill_(0, which, options_.dead_threshold);
  return n;
}

QuantizerOutput CosineQuantizerImpl::forward(const at::Tensor& z) {
  EGOM2P_CHECK(z.size(-1) == options_.dim, DataError, "quantizer: latent dim {} != codebook dim {}", z.size(-1),
               options_.dim);
  QuantizerOutput out;
  const at::Tensor flat = l2n(z.reshape({-1, options_.dim})).detach().to(torch::kFloat);
  at::Tensor idx, q;
  {
    torch::NoGradGuard no_grad;
    idx = flat.matmul(l2n(embed_).t()).argmax(-1);
    q = lookup(idx).reshape(z.sizes()).to(z.scalar_type());  // the codes before this step's update
    if (is_training() && update_codebook_) {
      ema_update(flat, idx);
      out.codes_replaced = replace_dead(flat, z.dim() > 1 ? z.size(0) : 1);  // takes effect from the next batch
    }
    const at::Tensor counts = torch::bincount(idx, {}, options_.codebook_size).to(torch::kDouble);
    const at::Tensor p = counts / counts.sum();
    out.perplexity = torch::exp(-(p * torch::log(p.clamp_min(1e-12))).sum()).item<double>();
    out.usage = (counts > 0).to(torch::kDouble).mean().item<double>();
  }
  out.indices = idx.reshape(z.sizes().slice(0, z.dim() - 1));
  out.commitment = options_.beta * torch::mse_loss(z, q.detach());
  out.quantized = z + (q - z).detach();
  return out;
}

double CosineQuantizerImpl::live_fraction() const {
  return (cluster_size_ >= options_.dead_threshold).to(torch::kDouble).mean().item<double>();
}

}  // namespace egom2p::models
