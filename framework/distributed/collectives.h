#pragma once
// Collective operations across the ranks of a data-parallel run (design.md §9). The base class is a
// single process, where every operation is the identity. `egom2p::distributed` installs a c10d
// process group as the process-wide instance, as torch.distributed's default group is: code deep
// inside a model (the VQ codebook's EMA, count-normalized losses) reaches it without it being
// threaded through every constructor, and a single-process run never notices.
//
// Every collective must be called by every rank, in the same order, with tensors of the same
// shapes: a rank that skips one blocks the others until the timeout.

#include <ATen/core/Tensor.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace egom2p {

class Collectives {
 public:
  virtual ~Collectives() = default;
  virtual int64_t rank() const { return 0; }
  virtual int64_t world_size() const { return 1; }
  bool is_main() const { return rank() == 0; }
  bool distributed() const { return world_size() > 1; }

  /// A collective in flight; wait() returns once its result is in place (or throws).
  class Work {
   public:
    virtual ~Work() = default;
    virtual void wait() {}
  };

  /// In place: every tensor becomes its sum over the ranks.
  virtual void all_reduce_sum(std::vector<at::Tensor>& tensors) { all_reduce_sum_async(tensors)->wait(); }
  /// The same, started in the background: `tensors` must stay alive and untouched until wait().
  virtual std::unique_ptr<Work> all_reduce_sum_async(std::vector<at::Tensor>& /*tensors*/) {
    return std::make_unique<Work>();
  }
  /// In place: the element-wise maximum over the ranks.
  virtual void all_reduce_max(std::vector<at::Tensor>& /*tensors*/) {}
  /// [W, ...]: every rank's `tensor` (same shape everywhere), in rank order.
  virtual at::Tensor all_gather(const at::Tensor& tensor) { return tensor.unsqueeze(0); }
  /// In place: every rank receives `root`'s values.
  virtual void broadcast(std::vector<at::Tensor>& /*tensors*/, int64_t /*root*/ = 0) {}
  virtual void barrier() {}
};

/// The process-wide collectives: a single process until set_collectives installs a process group.
Collectives& collectives();
void set_collectives(std::shared_ptr<Collectives> c);

/// The denominator that makes a count-normalized loss exact under data parallelism. A loss
/// sum_i l_i / N over the whole global batch is, on rank r, S_r / (N / W) with N summed over the
/// ranks: the ranks' gradients then average (as the gradient all-reduce does) to the gradient of
/// S / N. `local_count` is this rank's N_r (a scalar or a tensor of counts, e.g. per modality);
/// in a single process it is returned as it is. A collective: every rank calls it.
at::Tensor data_parallel_count(const at::Tensor& local_count);

/// Rows of a batch gathered from every rank into the order of the global batch (design.md §7 item 6:
/// rank r holds samples r, r + W, ...). `rows` is [B, ...] with the sample first; returns
/// [W * B, ...] with global sample j * W + r at row j * W + r. A single process gets `rows` back.
at::Tensor gather_global_batch(const at::Tensor& rows);

}  // namespace egom2p
