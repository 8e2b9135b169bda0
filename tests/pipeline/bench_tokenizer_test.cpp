#include "pipeline/bench_tokenizer.h"

#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "tests/test_support.h"

using namespace egom2p;
using Catch::Matchers::Contains;

TEST_CASE("bench tokenizer: a sequence tokenizer's encode and decode of random clips", "[unit][pipeline]") {
  const auto gaze = ModalityRegistry::global().create("gaze");
  const pipeline::TokenizerThroughput r = pipeline::time_sequence_tokenizer(*gaze, 8, 2);
  CHECK(r.codebook == gaze->make_tokenizer()->codebook_size());
  CHECK(r.parameters > 0);
  CHECK(r.clips() == 16);
  CHECK(r.encode_s > 0);
  CHECK(r.decode_s > 0);
  const auto rgb = ModalityRegistry::global().create("rgb");
  CHECK_THROWS_WITH(pipeline::time_sequence_tokenizer(*rgb, 1, 1), Contains("rgb is a video modality"));
}
