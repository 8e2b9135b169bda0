#include "framework/runtime/runtime.h"
#include "framework/config/config.h"

#include <ATen/Context.h>
#include <ATen/Parallel.h>
#include <malloc.h>
#include <catch2/catch.hpp>

#include <cstdlib>
#include <cstring>

using namespace egom2p;

TEST_CASE("init_runtime: threads from config, 0 = all cores", "[framework][runtime]") {
  RuntimeConfig rc;
  rc.threads = 1;
  RunContext ctx = init_runtime(rc, 3, "runs/t");
  CHECK(at::get_num_threads() == 1);
  CHECK(ctx.num_threads == 1);
  CHECK(ctx.seed == 3);
  CHECK(ctx.device.is_cpu());
  rc.threads = 0;
  ctx = init_runtime(rc, 0, "");
  CHECK(ctx.num_threads >= 1);
  CHECK(at::get_num_threads() == ctx.num_threads);
}

TEST_CASE("init_runtime: a CUDA device is used where CUDA is built in, a usage error elsewhere",
          "[framework][runtime]") {
  RuntimeConfig rc;
  rc.device = "cuda:0";
  if (at::hasCUDA()) {
    CHECK(init_runtime(rc, 0, "").device.is_cuda());
  } else {
    CHECK_THROWS_AS(init_runtime(rc, 0, ""), UsageError);
    CHECK_THROWS_WITH(init_runtime(rc, 0, ""),
                      Catch::Contains("runtime.device is 'cuda:0' but this LibTorch build has no CUDA"));
  }
}

TEST_CASE("tune_allocator: large blocks come from the heap, not mmap", "[framework][runtime]") {
  tune_allocator();
  const size_t before = mallinfo2().hblks;
  void* big = std::malloc(256 << 20);  // far above glibc's default 128 KiB mmap threshold
  REQUIRE(big != nullptr);
  std::memset(big, 1, 4096);
  CHECK(mallinfo2().hblks == before);  // no new mmap'ed block
  std::free(big);
  CHECK_THAT(describe_runtime(), Catch::Contains("malloc tuned"));
}
