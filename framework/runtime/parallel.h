#pragma once
// Work over independent items (recordings) on a few threads: the curation and synthesis
// commands parallelize this way, one item per task, the calling thread working too.

#include <cstddef>
#include <cstdint>
#include <functional>

namespace egom2p {

/// Calls fn(i) once for every i in [0, n), on min(workers, n) threads (at least one: the
/// caller's). Indices are handed out in increasing order; once a call throws, no new index is
/// handed out, and after every thread has finished the first exception is rethrown.
void parallel_for(size_t n, int64_t workers, const std::function<void(size_t)>& fn);

}  // namespace egom2p
