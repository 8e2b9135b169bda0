#include "models/sincos_posemb.h"

#include <ATen/ATen.h>
#include <catch2/catch.hpp>

#include <cmath>

using namespace egom2p::models;

TEST_CASE("sincos_1d: [sin(p w) | cos(p w)] with w_k = T^(-k/(D/2))", "[models][posemb]") {
  const at::Tensor e = sincos_1d(30, 8);
  REQUIRE(e.sizes() == at::IntArrayRef({30, 8}));
  CHECK(e.dtype() == at::kFloat);
  auto a = e.accessor<float, 2>();
  for (int p : {0, 1, 7, 29}) {
    for (int k = 0; k < 4; ++k) {
      const double w = std::pow(1e4, -k / 4.0);
      CHECK(a[p][k] == Approx(std::sin(p * w)).margin(1e-6));
      CHECK(a[p][4 + k] == Approx(std::cos(p * w)).margin(1e-6));
    }
  }
  CHECK_THROWS(sincos_1d(4, 7));  // odd width
}

TEST_CASE("sincos_3d: interleaved per axis, axes t,h,w, zero tail", "[models][posemb]") {
  // D = 256 (tiny model): c = 2 * (256 / 6) = 84 channels per axis, 252 used, 4 zero.
  const int64_t t = 5, h = 8, w = 8, dim = 256, c = 84;
  const at::Tensor e = sincos_3d(t, h, w, dim);
  REQUIRE(e.sizes() == at::IntArrayRef({t * h * w, dim}));
  CHECK(e.narrow(1, 3 * c, dim - 3 * c).abs().max().item<float>() == 0.0f);
  auto a = e.accessor<float, 2>();
  const int64_t pt = 3, ph = 5, pw = 2;
  const int64_t row = (pt * h + ph) * w + pw;  // row-major (t, h, w)
  const int64_t pos[3] = {pt, ph, pw};
  for (int axis = 0; axis < 3; ++axis) {
    for (int k : {0, 1, 20, 41}) {
      const double f = std::pow(1e4, -2.0 * k / c);
      CHECK(a[row][axis * c + 2 * k] == Approx(std::sin(pos[axis] * f)).margin(1e-6));
      CHECK(a[row][axis * c + 2 * k + 1] == Approx(std::cos(pos[axis] * f)).margin(1e-6));
    }
  }
  // Distinct positions get distinct embeddings.
  CHECK((e[0] - e[1]).abs().max().item<float>() > 0.1f);
}
