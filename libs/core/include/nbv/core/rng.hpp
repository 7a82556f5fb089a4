#pragma once
// The only source of randomness in the project. Every component that needs random numbers takes
// an Rng& (or a seed) explicitly; there is no global generator, so the same config and seed give
// the same run. Parallel work derives independent streams with fork(), keyed by the work item's
// index rather than the thread, so results do not depend on the thread count.

#include <cstdint>
#include <random>

#include "nbv/core/types.hpp"

namespace nbv {

/// Seeded pseudo-random generator (mt19937_64) with the draws the project needs.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : seed_(seed), engine_(splitmix64(seed)) {}

  std::uint64_t seed() const { return seed_; }
  /// Uniform in [lo, hi).
  double uniform(double lo = 0.0, double hi = 1.0) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }
  /// Uniform integer in [lo, hi] (inclusive).
  std::int64_t uniformInt(std::int64_t lo, std::int64_t hi) {
    return std::uniform_int_distribution<std::int64_t>(lo, hi)(engine_);
  }
  double normal(double mean, double stddev) {
    return std::normal_distribution<double>(mean, stddev)(engine_);
  }
  /// A direction drawn uniformly on the unit sphere.
  Vec3 unitVector();
  /// An independent generator for work item `stream`; same (seed, stream), same sequence.
  Rng fork(std::uint64_t stream) const { return Rng(splitmix64(seed_ ^ splitmix64(stream + 1))); }

  std::mt19937_64& engine() { return engine_; }

  static std::uint64_t splitmix64(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  }

 private:
  std::uint64_t seed_;
  std::mt19937_64 engine_;
};

}  // namespace nbv
