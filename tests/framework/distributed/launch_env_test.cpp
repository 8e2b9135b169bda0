// The launchers' environment variables (torchrun, slurm) that do not describe a rank are refused,
// naming the variable.
#include "framework/distributed/distributed.h"
#include "framework/runtime/error.h"

#include <catch2/catch.hpp>

#include <map>
#include <string>

namespace egom2p {
namespace {
using Catch::Contains;

TEST_CASE("launch_env: environments that do not describe a rank", "[unit][errors]") {
  const auto env = [](std::map<std::string, std::string> vars) {
    return launch_env([vars](const char* name) -> const char* {
      const auto it = vars.find(name);
      return it == vars.end() ? nullptr : it->second.c_str();
    });
  };
  CHECK_THROWS_WITH(env({{"WORLD_SIZE", "2"}}), Contains("WORLD_SIZE=2 is set but RANK is not"));
  CHECK_THROWS_WITH(env({{"SLURM_NTASKS", "2"}}), Contains("SLURM_NTASKS=2 is set but SLURM_PROCID is not"));
  CHECK_THROWS_WITH(env({{"WORLD_SIZE", "2"}, {"RANK", "2"}, {"MASTER_ADDR", "h"}, {"MASTER_PORT", "1"}}),
                    Contains("rank 2 is not below the world size 2"));
  CHECK_THROWS_WITH(env({{"WORLD_SIZE", "2"}, {"RANK", "1"}}), Contains("MASTER_ADDR"));
  CHECK_THROWS_WITH(env({{"WORLD_SIZE", "2"}, {"RANK", "1"}, {"MASTER_ADDR", "h"}, {"MASTER_PORT", "70000"}}),
                    Contains("MASTER_PORT=70000: not a port"));
}

}  // namespace
}  // namespace egom2p
