// A deterministic fuzzer of the readers of outside files (zip archives, pickles, torch.save files,
// TorchScript archives, .npy / .npz), built with AddressSanitizer and UndefinedBehaviorSanitizer: seed files are
// truncated at random lengths and have random bytes overwritten (anywhere, or in the headers and
// the zip directory, where the parsers branch), and every case must end in a value or an
// egom2p::Error; a crash, a sanitizer report, a hang or another exception fails the run.
//   fuzz_readers CASES_PER_SEED SEED_FILE...
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "framework/io/npy_file.h"
#include "framework/io/pickle.h"
#include "framework/io/torch_file.h"
#include "framework/io/torchscript_archive.h"
#include "framework/io/zip_archive.h"
#include "framework/runtime/error.h"

namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// A truncation, a few overwritten bytes, or both; overwrites favour the first and last 4 KiB.
std::string mutate(const std::string& seed, std::mt19937_64& rng) {
  std::string s = seed;
  const int kind = static_cast<int>(rng() % 3);
  if (kind != 1 && !s.empty()) s.resize(rng() % s.size());
  if (kind != 0 && !s.empty()) {
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int i = 0; i < flips; ++i) {
      size_t at = rng() % s.size();
      if (rng() % 2 && s.size() > 8192) at = rng() % 2 ? rng() % 4096 : s.size() - 1 - rng() % 4096;
      s[at] = static_cast<char>(rng() % 3 == 0 ? 0xFF : rng() % 256);
    }
  }
  return s;
}

/// The readers a file of this kind meets; true when it ended in a value or an egom2p::Error.
bool read_case(const std::string& data, const std::string& path, bool npy) {
  try {
    if (npy) {
      (void)egom2p::parse_npy(data, "case");
      return true;
    }
    {
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out.write(data.data(), static_cast<std::streamsize>(data.size()));
    }
    const auto has_entry = [&](const std::string& tail) {
      const egom2p::ZipReader zip(path);
      for (const auto& e : zip.entries())
        if (e.name.size() >= tail.size() && e.name.compare(e.name.size() - tail.size(), tail.size(), tail) == 0)
          return true;
      return false;
    };
    if (egom2p::looks_like_zip(path) && egom2p::ZipReader(path).find("arr_0.npy")) {
      (void)egom2p::read_npz(path);
    } else if (egom2p::looks_like_zip(path) && has_entry("/constants.pkl")) {
      (void)egom2p::read_script_archive(path);  // a TorchScript archive
    } else {
      (void)egom2p::read_torch_pickle(path);
    }
    return true;
  } catch (const egom2p::Error&) {
    return true;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: not an egom2p error: %s\n", e.what());
    return false;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: fuzz_readers CASES_PER_SEED SEED_FILE...\n");
    return 2;
  }
  const long cases = std::atol(argv[1]);
  const std::string scratch =
      (std::filesystem::temp_directory_path() / ("egom2p-fuzz-" + std::to_string(getpid()))).string();
  std::mt19937_64 rng(20261224);
  long total = 0, failed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 2; f < argc; ++f) {
    const std::string seed = read_all(argv[f]);
    const bool npy = std::string(argv[f]).size() > 4 &&
                     std::string(argv[f]).compare(std::string(argv[f]).size() - 4, 4, ".npy") == 0;
    for (long c = 0; c < cases; ++c, ++total) failed += !read_case(mutate(seed, rng), scratch, npy);
    // The seed's pickle alone, mutated in memory: the unpickler without the archive around it.
    if (!npy && egom2p::looks_like_zip(argv[f])) {
      const egom2p::ZipReader zip(argv[f]);
      for (const auto& e : zip.entries()) {
        if (e.name.size() < 8 || e.name.compare(e.name.size() - 8, 8, "data.pkl") != 0) continue;
        const std::string pkl = zip.read(e);
        for (long c = 0; c < cases * 4; ++c, ++total) {
          try {
            (void)egom2p::unpickle(mutate(pkl, rng), "case", {});
          } catch (const egom2p::Error&) {
          } catch (const std::exception& ex) {
            std::fprintf(stderr, "fuzz: not an egom2p error: %s\n", ex.what());
            ++failed;
          }
        }
      }
    }
  }
  std::remove(scratch.c_str());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("fuzz_readers: %ld cases over %d seed files in %.1f s, %ld not ending in a clear error\n", total,
              argc - 2, s, failed);
  return failed == 0 ? 0 : 1;
}
