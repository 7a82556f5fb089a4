#pragma once
// A parallel-for over an index range on oneTBB's shared worker pool (no threads are started per
// call). Callers write results into slot i of a pre-sized vector and draw randomness from streams
// forked by index, so the output is the same for any thread count and any schedule.

#include <cstddef>
#include <functional>

namespace nbv {

/// Number of worker threads to use when a config says 0 ("all cores").
unsigned resolveThreadCount(unsigned requested);

/// Calls fn(i) for every i in [0, n) on up to `threads` threads (0 = all cores); 1 runs the loop
/// on the calling thread in index order. fn must be safe to call concurrently for different i.
/// When fn throws, the remaining indices may be skipped and the first exception caught is
/// rethrown on the calling thread after every running call has returned.
void parallelFor(std::size_t n, unsigned threads, const std::function<void(std::size_t)>& fn);

}  // namespace nbv
