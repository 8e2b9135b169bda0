#include "framework/distributed/collectives.h"

#include <ATen/ATen.h>

#include <mutex>

namespace egom2p {
namespace {
std::mutex g_mutex;
std::shared_ptr<Collectives>& instance() {
  static std::shared_ptr<Collectives> c = std::make_shared<Collectives>();
  return c;
}
}  // namespace

Collectives& collectives() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return *instance();
}

void set_collectives(std::shared_ptr<Collectives> c) {
  std::lock_guard<std::mutex> lock(g_mutex);
  instance() = c ? std::move(c) : std::make_shared<Collectives>();
}

at::Tensor data_parallel_count(const at::Tensor& local_count) {
  Collectives& c = collectives();
  if (!c.distributed()) return local_count;
  std::vector<at::Tensor> t{local_count.detach().to(at::kDouble).clone()};
  c.all_reduce_sum(t);
  return (t[0] / static_cast<double>(c.world_size())).to(local_count.scalar_type());
}

at::Tensor gather_global_batch(const at::Tensor& rows) {
  Collectives& c = collectives();
  if (!c.distributed()) return rows;
  const at::Tensor all = c.all_gather(rows.contiguous());  // [W, B, ...]
  std::vector<int64_t> shape(all.sizes().begin(), all.sizes().end());
  shape.erase(shape.begin());
  shape[0] *= c.world_size();
  return all.transpose(0, 1).contiguous().view(shape);  // [B, W, ...] -> [B * W, ...]
}

}  // namespace egom2p
