// The yardsticks beside pretraining's validation loss: unigram and per-position code statistics.
#include "framework/tokens/token_baselines.h"
#include "framework/tokens/sample_stream.h"
#include "tests/test_support.h"

#include <ATen/ATen.h>

#include <cmath>

using namespace egom2p;

namespace {

// One dataset whose clips are the given token rows (modality 0), and modality 1 nowhere.
class RowsSource final : public TokenSource {
 public:
  explicit RowsSource(std::vector<std::vector<int64_t>> rows) : rows_(std::move(rows)) {}
  int64_t num_modalities() const override { return 2; }
  std::vector<int64_t> dataset_sizes() const override { return {static_cast<int64_t>(rows_.size())}; }
  std::vector<at::Tensor> tokens(int64_t, int64_t clip) const override {
    return {at::tensor(rows_[static_cast<size_t>(clip)], at::kLong), at::Tensor()};
  }

 private:
  std::vector<std::vector<int64_t>> rows_;
};

}  // namespace

TEST_CASE("token baselines: unigram and per-position cross-entropies equal the hand-computed ones", "[unit][tokendb]") {
  // 3 codes, 2 positions. Training clips [0, 1] and [0, 2]; the validation clip [0, 1].
  const RowsSource train({{0, 1}, {0, 2}}), val({{0, 1}});
  const std::vector<TokenLayout> layouts{{{2}, 3}, {{4}, 5}};
  const std::vector<TokenBaseline> b = token_baselines(train, val, layouts);
  REQUIRE(b.size() == 2);
  // Code counts 2, 1, 1 of 4: unigram p = (count + 1) / 7 = 3/7, 2/7, 2/7.
  CHECK(b[0].unigram == Approx(-(std::log(3.0 / 7) + std::log(2.0 / 7)) / 2).epsilon(1e-12));
  // Position 0 saw code 0 twice: p = (2 + 3 * 3/7) / (2 + 3) = 23/35. Position 1 saw code 1 once
  // of 2: p = (1 + 3 * 2/7) / (2 + 3) = 13/35.
  CHECK(b[0].per_position == Approx(-(std::log(23.0 / 35) + std::log(13.0 / 35)) / 2).epsilon(1e-12));
  CHECK(b[0].per_position < b[0].unigram);
  // A modality that no clip has: no baseline.
  CHECK(std::isnan(b[1].unigram));
  CHECK(std::isnan(b[1].per_position));
}

TEST_CASE("token baselines: a code never seen at a position still gets its smoothed share", "[unit][tokendb]") {
  const RowsSource train({{0, 0}, {0, 0}}), val({{2, 2}});
  const std::vector<TokenBaseline> b = token_baselines(train, val, {{{2}, 3}, {{1}, 2}});
  // unigram p(2) = 1 / 7; per position p(2) = (0 + 3 * 1/7) / (2 + 3) = 3/35.
  CHECK(b[0].unigram == Approx(-std::log(1.0 / 7)).epsilon(1e-12));
  CHECK(b[0].per_position == Approx(-std::log(3.0 / 35)).epsilon(1e-12));
  // Only the first max_clips clips (evenly spaced) are counted: one training clip of two.
  const RowsSource mixed({{0, 0}, {2, 2}});
  CHECK(token_baselines(mixed, val, {{{2}, 3}, {{1}, 2}}, 1)[0].unigram == Approx(-std::log(1.0 / 5)).epsilon(1e-12));
}

TEST_CASE("token priors: score any tokens of a modality, one clip or a batch", "[unit][tokendb]") {
  const RowsSource train({{0, 1}, {0, 2}});
  const TokenPriors priors(train, {{{2}, 3}, {{4}, 5}});
  // The hand-computed probabilities of the first test: p(0 at 0) = 23/35, p(1 at 1) = 13/35,
  // p(2 at 1) = 13/35 (seen once there, like code 1); p(1 at 0) = (0 + 3 * 2/7) / 5 = 6/35.
  const TokenBaseline one = priors.cross_entropy(0, at::tensor(std::vector<int64_t>{0, 1}, at::kLong));
  CHECK(one.per_position == Approx(-(std::log(23.0 / 35) + std::log(13.0 / 35)) / 2).epsilon(1e-12));
  const at::Tensor batch = at::tensor(std::vector<int64_t>{0, 2, 1, 1}, at::kLong).view({2, 2});
  const TokenBaseline two = priors.cross_entropy(0, batch);
  CHECK(two.per_position ==
        Approx(-(std::log(23.0 / 35) + std::log(13.0 / 35) + std::log(6.0 / 35) + std::log(13.0 / 35)) / 4)
            .epsilon(1e-12));
  CHECK(two.unigram == Approx(-(std::log(3.0 / 7) + 3 * std::log(2.0 / 7)) / 4).epsilon(1e-12));
  // No training tokens of modality 1: no prior. A clip of the wrong length is refused.
  CHECK(std::isnan(priors.cross_entropy(1, at::zeros({4}, at::kLong)).per_position));
  CHECK_THROWS_WITH(priors.cross_entropy(0, at::zeros({3}, at::kLong)),
                    Catch::Contains("modality 0 has 2 tokens per clip, got tokens of shape [3]"));
}
