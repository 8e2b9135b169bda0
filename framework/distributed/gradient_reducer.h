#pragma once
// Data-parallel gradient averaging (design.md §9) for the shared trainer: the parameters' gradients
// are all-reduced in flattened buckets of about `bucket_mb` each, in reverse registration order
// (roughly the order backward produces them). With `overlap`, a bucket is sent while backward is
// still computing the earlier layers: a hook on each parameter copies its finished gradient into
// the bucket, and a bucket whose parameters are all in is started at once. Buckets are always
// started in the same order on every rank (a collective is matched by its position in the
// sequence), so a parameter that gets no gradient this step (a head without targets on this
// rank) holds its bucket, and the ones after it, until backward is over; it then contributes
// zeros, or nothing when no rank has a gradient for it (AdamW then skips it, as it would in one
// process).

#include "framework/distributed/collectives.h"

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

namespace egom2p {

class GradientReducer {
 public:
  GradientReducer(std::vector<at::Tensor> parameters, double bucket_mb, bool overlap);
  ~GradientReducer();
  GradientReducer(const GradientReducer&) = delete;
  GradientReducer& operator=(const GradientReducer&) = delete;

  /// Before each micro-batch's backward: only the last one of a step sends (accumulation).
  void begin_backward(bool last_micro);
  /// After the last backward of a step: sends what is left, waits, and leaves every parameter's
  /// .grad equal to the mean over the ranks.
  void finish();

  /// Parameter indices of each bucket, in the order they are sent (for tests and logs).
  const std::vector<std::vector<size_t>>& buckets() const { return bucket_params_; }

  /// Bucket assignment: consecutive parameters of `numels` (already in send order) grouped until
  /// a bucket holds at least `bucket_elements`; a parameter is never split.
  static std::vector<std::vector<size_t>> assign_buckets(const std::vector<int64_t>& numels, int64_t bucket_elements);

 private:
  struct Bucket;
  void on_gradient(size_t param, const at::Tensor& grad);
  void launch_ready();  // starts buckets in order while the next one is complete
  void launch(size_t bucket);

  std::vector<at::Tensor> params_;
  std::vector<std::vector<size_t>> bucket_params_;
  std::vector<std::unique_ptr<Bucket>> buckets_;
  std::vector<size_t> bucket_of_, offset_of_;  // per parameter
  std::vector<unsigned> hooks_;                // per parameter, with overlap
  std::vector<bool> filled_;                   // per parameter: its gradient is in its bucket
  bool overlap_ = true;
  bool sending_ = false;  // inside the last micro-batch's backward
  size_t next_launch_ = 0;
  std::mutex mutex_;  // hooks may run on autograd worker threads
};

}  // namespace egom2p
