// parallelFor on TBB: every index once, the same output for any thread count, errors propagated,
// nested calls complete (an evaluation inside a parallel batch may itself run in parallel).
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "nbv/core/parallel.hpp"
#include "nbv/core/rng.hpp"

namespace nbv {
namespace {

// Item i draws from its own forked stream: what the library's callers do.
std::vector<double> draws(unsigned threads) {
  const Rng root(42);
  std::vector<double> out(5000);
  parallelFor(out.size(), threads, [&](std::size_t i) {
    Rng rng = root.fork(i);
    double s = 0;
    for (std::size_t k = 0; k < 1 + i % 17; ++k) s += rng.uniform(0, 1);  // uneven work per item
    out[i] = s;
  });
  return out;
}

TEST(ParallelFor, SameOutputForAnyThreadCount) {
  const std::vector<double> one = draws(1);
  for (unsigned t : {2u, 3u, 8u, 0u}) EXPECT_EQ(draws(t), one) << t << " threads";
}

TEST(ParallelFor, EveryIndexExactlyOnceAndNoMoreThreadsThanAsked) {
  std::vector<std::atomic<int>> hits(2000);
  std::atomic<int> running{0}, peak{0};
  parallelFor(hits.size(), 2, [&](std::size_t i) {
    const int now = ++running;
    int p = peak.load();
    while (now > p && !peak.compare_exchange_weak(p, now)) {
    }
    hits[i]++;
    --running;
  });
  for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
  EXPECT_LE(peak.load(), 2);
  int calls = 0;
  parallelFor(0, 4, [&](std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelFor, OneThreadRunsInOrderOnTheCaller) {
  std::vector<std::size_t> order;
  const auto caller = std::this_thread::get_id();
  bool same_thread = true;
  parallelFor(100, 1, [&](std::size_t i) {
    order.push_back(i);
    same_thread = same_thread && std::this_thread::get_id() == caller;
  });
  ASSERT_EQ(order.size(), 100u);
  for (std::size_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], i);
  EXPECT_TRUE(same_thread);
}

TEST(ParallelFor, TheExceptionReachesTheCaller) {
  try {
    parallelFor(1000, 2, [](std::size_t i) {
      if (i == 500) throw std::invalid_argument("item 500");
    });
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "item 500");
  }
}

TEST(ParallelFor, NestedCallsComplete) {
  std::vector<std::vector<int>> out(16, std::vector<int>(64, 0));
  parallelFor(out.size(), 2, [&](std::size_t i) {
    parallelFor(out[i].size(), 2, [&](std::size_t j) { out[i][j] = static_cast<int>(i * 100 + j); });
  });
  for (std::size_t i = 0; i < out.size(); ++i)
    for (std::size_t j = 0; j < out[i].size(); ++j) EXPECT_EQ(out[i][j], static_cast<int>(i * 100 + j));
}

}  // namespace
}  // namespace nbv
