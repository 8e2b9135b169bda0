// A deterministic fuzzer of every reader of outside files, built with AddressSanitizer and
// UndefinedBehaviorSanitizer. Each seed is mutated (tests/fuzz/mutate.h) and handed to its
// reader; every case must end in a value or an egom2p::Error. A crash, a sanitizer report, a
// hang (10 s per case), a leak or another exception fails the run.
//   fuzz_readers CASES KIND[=SEED_FILE]...
// KIND: torch (torch.save / TorchScript / .npz archives), pickle (the data.pkl of a torch.save
// archive, alone), npy, config (YAML configs and --set overrides), table (CSV / whitespace
// tables), tum, kitti, euroc, clip_meta, manifest, index, shard, video, aria_calibration (an
// Aria device calibration JSON), aria_cad (Aria CAD extrinsics). Without a file, the seed is the
// harness's own (fuzz_seeds.cpp).
#include "tests/fuzz/fuzz_seeds.h"
#include "tests/fuzz/fuzz_targets.h"
#include "tests/fuzz/mutate.h"

#include "framework/runtime/error.h"
#include "framework/runtime/log.h"

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>

namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "fuzz_readers: cannot read seed %s\n", path.c_str());
    std::exit(2);
  }
  return {std::istreambuf_iterator<char>(in), {}};
}

// What the SIGALRM handler reports: the case that hung, whose input stays in the scratch folder.
char g_hung_message[512] = "fuzz_readers: a case hung\n";

extern "C" void on_hang(int) {
  const ssize_t n = ::write(2, g_hung_message, std::strlen(g_hung_message));
  (void)n;
  std::_Exit(1);
}

struct KindCount {
  long cases = 0, failed = 0;
  double seconds = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: fuzz_readers CASES KIND[=SEED_FILE]...\n");
    return 2;
  }
  const long cases = std::atol(argv[1]);
  egom2p::log::set_level(egom2p::log::Level::kError);  // the readers' warnings, thousands of them
  const std::filesystem::path scratch =
      std::filesystem::temp_directory_path() / ("egom2p-fuzz-" + std::to_string(getpid()));
  std::filesystem::create_directories(scratch);
  std::mt19937_64 rng(20261224);
  std::signal(SIGALRM, on_hang);
  std::map<std::string, KindCount> counts;
  for (int a = 2; a < argc; ++a) {
    const std::string arg = argv[a];
    const size_t eq = arg.find('=');
    const std::string kind = arg.substr(0, eq);
    const egom2p::fuzz::Target* target = egom2p::fuzz::find_target(kind);
    if (target == nullptr) {
      std::fprintf(stderr, "fuzz_readers: unknown kind '%s'\n", kind.c_str());
      return 2;
    }
    std::string seed = eq == std::string::npos ? egom2p::fuzz::builtin_seed(kind, (scratch / "seed").string())
                                               : read_all(arg.substr(eq + 1));
    if (kind == "pickle") seed = egom2p::fuzz::pickle_of(seed, (scratch / "seed.zip").string());  // data.pkl alone
    KindCount& count = counts[kind];
    const auto t0 = std::chrono::steady_clock::now();
    const std::string path = (scratch / ("case" + target->extension)).string();
    for (long c = 0; c < cases; ++c) {
      const std::string data =
          target->text ? egom2p::fuzz::mutate_text(seed, rng) : egom2p::fuzz::mutate_bytes(seed, rng);
      std::snprintf(g_hung_message, sizeof g_hung_message,
                    "fuzz_readers: %s case %ld ran over 10 s; its input is kept: %s\n", kind.c_str(), c, path.c_str());
      alarm(10);  // a hang ends the run (on_hang)
      count.failed += !egom2p::fuzz::run_case(*target, data, path);
      alarm(0);
      ++count.cases;
    }
    count.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  std::filesystem::remove_all(scratch);
  long total = 0, failed = 0;
  for (const auto& [kind, c] : counts) {
    std::printf("fuzz_readers: %-10s %6ld cases in %6.1f s, %ld not ending in a clear error\n", kind.c_str(), c.cases,
                c.seconds, c.failed);
    total += c.cases;
    failed += c.failed;
  }
  std::printf("fuzz_readers: %ld cases over %zu kinds, %ld not ending in a clear error\n", total, counts.size(),
              failed);
  return failed == 0 ? 0 : 1;
}
