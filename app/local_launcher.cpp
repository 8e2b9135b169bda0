#include "app/local_launcher.h"

#include "app/cli_common.h"

#include "framework/io/file_read.h"
#include "framework/runtime/error.h"
#include "framework/runtime/log.h"

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <thread>
#include <vector>

namespace egom2p::app {
namespace {

std::atomic<int> g_forward_signal{0};
void on_signal(int sig) { g_forward_signal = sig; }

/// This process's argv, from the kernel (so no caller has to keep main's argv around).
std::vector<std::string> own_command_line() {
  const std::string all = read_file_or_empty("/proc/self/cmdline");
  std::vector<std::string> args;
  std::string cur;
  for (char c : all) {
    if (c == '\0') {
      args.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  EGOM2P_CHECK(!args.empty(), IoError, "/proc/self/cmdline: cannot read this process's command line");
  return args;
}

std::vector<std::string> without_nproc(const std::vector<std::string>& args) {
  std::vector<std::string> out;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--nproc") {
      ++i;  // and its value
      continue;
    }
    if (args[i].rfind("--nproc=", 0) == 0) continue;
    out.push_back(args[i]);
  }
  return out;
}

/// A TCP port on the loopback that was free a moment ago (the kernel's pick).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  EGOM2P_CHECK(fd >= 0, IoError, "cannot open a socket to find a free port for the rendezvous");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0;
  ::close(fd);
  EGOM2P_CHECK(ok, IoError, "cannot bind a loopback socket to find a free port for the rendezvous");
  return ntohs(addr.sin_port);
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return fmt::format("exited with status {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return fmt::format("was killed by signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
  return fmt::format("ended with wait status {}", status);
}

}  // namespace

void add_nproc_option(CLI::App& cmd, int64_t& nproc) {
  cmd.add_option("--nproc", nproc,
                 "start N processes on this machine as one data-parallel run (like torchrun --nproc-per-node; "
                 "the cores are shared among them)")
      ->check(positive_number())
      ->capture_default_str();
}

bool should_launch_ranks(int64_t nproc) { return nproc > 1 && launch_env().world_size == 1; }

void run_local_ranks(int64_t nproc, const DistributedConfig& config, const std::map<std::string, std::string>& env,
                     double grace_s) {
  const std::vector<std::string> args = without_nproc(own_command_line());
  const int port = free_port();
  log::info("launching {} local ranks (rendezvous 127.0.0.1:{})", nproc, port);
  std::fflush(stdout);
  std::fflush(stderr);
  std::vector<pid_t> pids;
  for (int64_t r = 0; r < nproc; ++r) {
    const pid_t pid = ::fork();
    EGOM2P_CHECK(pid >= 0, IoError, "fork failed while starting rank {}", r);
    if (pid == 0) {
      ::setenv("RANK", std::to_string(r).c_str(), 1);
      ::setenv("LOCAL_RANK", std::to_string(r).c_str(), 1);
      ::setenv("WORLD_SIZE", std::to_string(nproc).c_str(), 1);
      ::setenv("LOCAL_WORLD_SIZE", std::to_string(nproc).c_str(), 1);
      ::setenv("MASTER_ADDR", "127.0.0.1", 1);
      ::setenv("MASTER_PORT", std::to_string(port).c_str(), 1);
      for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
      std::vector<char*> argv;
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv("/proc/self/exe", argv.data());
      std::fprintf(stderr, "egom2p: error: rank %lld: cannot execute /proc/self/exe\n", static_cast<long long>(r));
      ::_exit(127);
    }
    pids.push_back(pid);
  }
  auto old_int = std::signal(SIGINT, on_signal);
  auto old_term = std::signal(SIGTERM, on_signal);
  std::vector<bool> done(pids.size(), false);
  int64_t first_failed = -1;
  int first_status = 0;
  std::chrono::steady_clock::time_point deadline;
  size_t running = pids.size();
  while (running > 0) {
    if (const int sig = g_forward_signal.exchange(0))
      for (size_t r = 0; r < pids.size(); ++r)
        if (!done[r]) ::kill(pids[r], sig);
    for (size_t r = 0; r < pids.size(); ++r) {
      if (done[r]) continue;
      int status = 0;
      if (::waitpid(pids[r], &status, WNOHANG) != pids[r]) continue;
      done[r] = true;
      --running;
      const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      if (!ok && first_failed < 0) {
        first_failed = static_cast<int64_t>(r);
        first_status = status;
        deadline = std::chrono::steady_clock::now() +
                   std::chrono::milliseconds(static_cast<int64_t>((config.timeout_s + grace_s) * 1000));
      }
    }
    if (first_failed >= 0 && running > 0 && std::chrono::steady_clock::now() > deadline) {
      for (size_t r = 0; r < pids.size(); ++r)
        if (!done[r]) {
          log::warn("rank {} is still running {} s after rank {} failed: killing it", r, config.timeout_s + grace_s,
                    first_failed);
          ::kill(pids[r], SIGKILL);
        }
      deadline = std::chrono::steady_clock::time_point::max();
    }
    if (running > 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  EGOM2P_CHECK(first_failed < 0, DistributedError, "rank {} of {} {}; the run stopped (resume it with --resume)",
               first_failed, nproc, describe_status(first_status));
}

}  // namespace egom2p::app
