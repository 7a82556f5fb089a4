#pragma once
// A minimal parallel-for over an index range. Work is split into contiguous chunks handed out
// dynamically; callers write results into slot i of a pre-sized vector, so the output is the same
// for any thread count.

#include <cstddef>
#include <functional>

namespace nbv {

/// Number of worker threads to use when a config says 0 ("all cores").
unsigned resolveThreadCount(unsigned requested);

/// Calls fn(i) for every i in [0, n) on up to `threads` threads (0 = all cores). fn must be safe to
/// call concurrently for different i. Exceptions thrown by fn are rethrown (the first one) after
/// all threads have joined.
void parallelFor(std::size_t n, unsigned threads, const std::function<void(std::size_t)>& fn);

}  // namespace nbv
