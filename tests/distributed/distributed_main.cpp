// Catch2's main for the distributed tests, which also serves as the worker processes' main.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "tests/distributed/worker.h"

#include <cstdlib>

int main(int argc, char** argv) {
  if (const char* scenario = std::getenv("EGOM2P_DIST_WORKER")) return egom2p::test::run_distributed_worker(scenario);
  return Catch::Session().run(argc, argv);
}
