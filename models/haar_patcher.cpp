#include "models/haar_patcher.h"

#include "framework/runtime/error.h"

#include <ATen/ATen.h>

#include <array>
#include <cmath>

namespace egom2p::models {
namespace {

const double kInvSqrt2 = 1.0 / std::sqrt(2.0);

// One Haar split along `dim`: an odd length is first extended by reflection (x[n-2]), as the
// reference's reflect padding of one sample at the end does. Returns {low, high}.
std::array<at::Tensor, 2> haar_split(at::Tensor x, int64_t dim) {
  const int64_t n = x.size(dim);
  if (n % 2 == 1) {
    EGOM2P_CHECK(n >= 2, DataError, "haar: cannot reflect-pad a length-1 axis");
    x = at::cat({x, x.narrow(dim, n - 2, 1)}, dim);
  }
  const at::Tensor pairs = x.unflatten(dim, {x.size(dim) / 2, 2});
  const at::Tensor even = pairs.select(dim + 1, 0), odd = pairs.select(dim + 1, 1);
  return {(even + odd) * kInvSqrt2, (even - odd) * kInvSqrt2};
}

// Inverse of `split` along `dim`: interleaves (l + h) / sqrt2 and (l - h) / sqrt2.
at::Tensor haar_merge(const at::Tensor& low, const at::Tensor& high, int64_t dim) {
  const at::Tensor even = (low + high) * kInvSqrt2, odd = (low - high) * kInvSqrt2;
  return at::stack({even, odd}, dim + 1).flatten(dim, dim + 1);
}

at::Tensor dwt(const at::Tensor& x) {
  // Along T, then H, then W; bands [LLL, LLH, LHL, LHH, HLL, HLH, HHL, HHH] (T letter first).
  std::vector<at::Tensor> bands;
  for (const at::Tensor& t_band : haar_split(x, 2))
    for (const at::Tensor& h_band : haar_split(t_band, 3))
      for (const at::Tensor& w_band : haar_split(h_band, 4)) bands.push_back(w_band);
  return at::cat(bands, 1) / (2 * std::sqrt(2.0));
}

at::Tensor idwt(const at::Tensor& x) {
  const std::vector<at::Tensor> b = (x * (2 * std::sqrt(2.0))).chunk(8, 1);
  std::vector<at::Tensor> t_bands;
  for (int i = 0; i < 2; ++i) {
    const at::Tensor h_low = haar_merge(b[4 * i + 0], b[4 * i + 1], 4);
    const at::Tensor h_high = haar_merge(b[4 * i + 2], b[4 * i + 3], 4);
    t_bands.push_back(haar_merge(h_low, h_high, 3));
  }
  return haar_merge(t_bands[0], t_bands[1], 2);
}

}  // namespace

int64_t haar_frames(int64_t frames, int64_t levels) {
  int64_t t = frames + (int64_t{1} << levels) - 1;
  for (int64_t i = 0; i < levels; ++i) t = (t + 1) / 2;
  return t;
}

at::Tensor haar_patch(const at::Tensor& x, int64_t levels) {
  EGOM2P_CHECK(x.dim() == 5, DataError, "haar: expected [B, C, T, H, W] video");
  const int64_t p = int64_t{1} << levels;
  EGOM2P_CHECK(x.size(3) % p == 0 && x.size(4) % p == 0, DataError,
               "haar: frame size {}x{} is not divisible by the patch size {}", x.size(4), x.size(3), p);
  // Frame 0 repeated p-1 extra times: the first latent frame then depends on frame 0 alone.
  at::Tensor y = at::cat({x.narrow(2, 0, 1).expand({-1, -1, p - 1, -1, -1}), x}, 2);
  for (int64_t i = 0; i < levels; ++i) y = dwt(y);
  return y;
}

at::Tensor haar_unpatch(const at::Tensor& x, int64_t levels) {
  EGOM2P_CHECK(x.dim() == 5 && x.size(1) % (int64_t{1} << (3 * levels)) == 0, DataError,
               "haar: expected [B, C * 8^{}, t, h, w] bands", levels);
  at::Tensor y = x;
  for (int64_t i = 0; i < levels; ++i) y = idwt(y);
  const int64_t p = int64_t{1} << levels;
  return y.narrow(2, p - 1, y.size(2) - (p - 1));
}

}  // namespace egom2p::models
