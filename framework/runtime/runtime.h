#pragma once
// Process start-up (design.md §12): allocator settings, OMP_WAIT_POLICY, threads, device.

#include <c10/core/Device.h>

#include <chrono>
#include <cstdint>
#include <string>

namespace egom2p {

/// Seconds from t0 to now on the steady clock: the timings benches and commands print.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct RuntimeConfig;

/// glibc malloc: never mmap big blocks and never trim the heap, so the same large tensors are
/// reused every step instead of being mapped and faulted in again (4-6x faster training).
/// Call before the first tensor is allocated.
void tune_allocator();

/// libgomp reads OMP_WAIT_POLICY once, when it loads (before main). When the variable is unset
/// this sets it to PASSIVE (spinning workers steal the 2 cores from the main thread) and
/// re-executes the binary; returns only when no re-exec happened. EGOM2P_NO_REEXEC=1 disables it.
void reexec_with_omp_wait_policy(char** argv);

/// What a run needs from the runtime; passed explicitly (no global state).
struct RunContext {
  c10::Device device{c10::kCPU};
  int64_t num_threads = 1;
  int64_t seed = 0;
  std::string out;
};

/// Intra-op threads of LibTorch and of the BLAS it loaded (OpenBLAS keeps a pool of its own).
void set_threads(int64_t threads);

/// Applies the allocator settings, threads (0 = all cores), and checks the device is usable.
/// Commands call it after reading their config, before their first tensor.
RunContext init_runtime(const RuntimeConfig& runtime, int64_t seed, const std::string& out);

/// This process's memory from /proc/self/status, in bytes (0 where the kernel does not say):
/// resident now, its peak, and the resident split into private (anonymous) and file-backed pages.
struct MemoryUsage {
  int64_t rss = 0, peak_rss = 0, rss_anon = 0, rss_file = 0;
};
MemoryUsage memory_usage();

/// One line about the runtime for logs: threads, BLAS, OMP_WAIT_POLICY, allocator.
std::string describe_runtime();

}  // namespace egom2p
