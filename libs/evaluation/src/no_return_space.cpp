#include "nbv/evaluation/no_return_space.hpp"

#include <algorithm>

#include "nbv/core/error.hpp"

namespace nbv::evaluation {

NoReturnSpace::NoReturnSpace(const map::VoxelGrid& filter_grid) : filter_(filter_grid) {
  if (filter_grid.count() >= 0xffffffffULL)
    throw InputError("no-return space: filter grid of " + std::to_string(filter_grid.count()) +
                     " voxels exceeds the 32-bit index it is saved with");
  bits_.assign((filter_grid.count() + 63) / 64, 0);
}

std::size_t NoReturnSpace::record(const Vec3& origin_W, const std::vector<Vec3f>& ends_W,
                                  const map::OccupancyMap& map) {
  std::size_t added = 0;
  // Only the filter grid: the map stores nothing beyond it.
  walkNoReturnRays(origin_W, ends_W, kRaysPerFrame, filter_.bounds(), filter_.resolution_m,
                   [&](const Vec3&, const map::VoxelIndex& v) {
                     if (!filter_.contains(v)) return;
                     const std::size_t li = filter_.linear(v);
                     if (test(li) || map.state(v) != map::VoxelState::Unknown) return;
                     bits_[li >> 6] |= std::uint64_t(1) << (li & 63);
                     ++count_;
                     ++added;
                   });
  return added;
}

std::vector<std::uint32_t> NoReturnSpace::indices() const {
  std::vector<std::uint32_t> out;
  out.reserve(count_);
  for (std::size_t w = 0; w < bits_.size(); ++w)
    for (std::uint64_t b = bits_[w]; b; b &= b - 1)
      out.push_back(static_cast<std::uint32_t>(64 * w + static_cast<std::size_t>(__builtin_ctzll(b))));
  return out;
}

void NoReturnSpace::restore(const std::vector<std::uint32_t>& indices) {
  std::fill(bits_.begin(), bits_.end(), 0);
  count_ = 0;
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const std::uint32_t li = indices[k];
    const std::string at = "no-return space index " + std::to_string(li) + " (entry " + std::to_string(k) + ")";
    if (li >= filter_.count()) throw InputError(at + " lies outside the filter grid of " + std::to_string(filter_.count()) + " voxels");
    if (k > 0 && li <= indices[k - 1]) throw InputError(at + " is not above the previous entry");
    bits_[li >> 6] |= std::uint64_t(1) << (li & 63);
    ++count_;
  }
}

}  // namespace nbv::evaluation
