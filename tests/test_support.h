#pragma once
// Helpers shared by the tests: temp folders, the real-data folder, running the CLI.

// c10's logging header (glog's, in this LibTorch build) defines CHECK as a fatal assertion; read
// before Catch, Catch's CHECK replaces it for good (its include guard keeps a later
// <torch/torch.h> from defining it again), so a test's CHECKs are always Catch's.
#include <c10/util/Logging.h>
#include <catch2/catch.hpp>

#include "framework/io/file_read.h"

#include <sys/wait.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace egom2p::test {

/// A fresh folder under the system temp dir, removed at scope exit.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ =
        std::filesystem::temp_directory_path() / ("egom2p-test-" + std::to_string(rd()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

/// The file's text, or "" when it is missing.
inline std::string read_text(const std::filesystem::path& p) { return egom2p::read_file_or_empty(p); }

/// A file of the real-data folder (../shared/realdata), or "" after a WARN when it is missing;
/// under CI=true a missing folder FAILs instead.
inline std::string realdata(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(EGOM2P_REALDATA_DIR) / relative;
  if (std::filesystem::exists(p)) return p.string();
  const char* ci = std::getenv("CI");
  if (ci && std::string(ci) == "true") FAIL("real data missing under CI: " << p);
  WARN("real data missing, test skipped: " << p);
  return "";
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

/// Runs a shell command, capturing stdout+stderr.
inline CommandResult run_command(const std::string& command) {
  CommandResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// Runs the built `egom2p` binary with `args` (EGOM2P_BINARY: every test target defines it).
inline CommandResult egom2p_cli(const std::string& args) {
  return run_command(std::string(EGOM2P_BINARY) + " " + args);
}

/// Whether Debian's python3 imports `module` (tests checked against Python skip without it;
/// scripts/setup.sh installs python3-numpy and python3-torch for them).
inline bool python_has(const std::string& module) {
  return run_command("/usr/bin/python3 -c 'import " + module + "'").exit_code == 0;
}

/// Runs `script` with python3, from a file in `dir` (the test's temporary folder).
inline CommandResult run_python(const std::filesystem::path& dir, const std::string& script) {
  write_text(dir / "script.py", script);
  return run_command("/usr/bin/python3 " + (dir / "script.py").string());
}

/// The message of the `E` that `f` throws, "(no error)" when it throws none (another exception
/// passes through and fails the test).
template <class E, class F>
std::string error_message(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "(no error)";
}

/// The values of a name -> plugin map, in name order (what curation takes).
template <class Map>
std::vector<typename Map::mapped_type> values_of(const Map& map) {
  std::vector<typename Map::mapped_type> out;
  for (const auto& kv : map) out.push_back(kv.second);
  return out;
}

}  // namespace egom2p::test
