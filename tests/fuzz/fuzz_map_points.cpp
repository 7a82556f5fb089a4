// Point clouds into both map backends ("fast" and "octomap") of a small volume. The bytes decode to
// a map setup and a sequence of scans whose origins and points may be anywhere, NaN, infinite or
// huge. Points beyond the filter volume are carved (map.far_points: carve, the default) or, when
// the setup says so, dropped; scans may carry no-return rays and be discretized. Each scan goes into
// both maps; an InputError is an accepted rejection, but both backends must make the same
// decision, and after every scan they must agree exactly on the state and log-odds of every
// exploration voxel. Any disagreement aborts.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>

#include "fuzz_util.hpp"
#include "nbv/core/error.hpp"
#include "nbv/map/occupancy_map.hpp"

namespace {

/// Reads bytes front to back; past the end every read is 0.
struct Reader {
  const std::uint8_t* data;
  std::size_t size, pos = 0;
  bool done() const { return pos >= size; }
  std::uint8_t byte() { return pos < size ? data[pos++] : 0; }
  /// A coordinate: mostly fixed point within +-2 m of `centre` (inside, near and beyond the
  /// filter volume), sometimes a special value (NaN, inf, huge, tiny).
  double coord(double centre) {
    const std::uint8_t tag = byte();
    const int16_t raw = static_cast<int16_t>(static_cast<uint16_t>(byte()) << 8 | byte());
    if (tag < 0xE0) return centre + raw / 16384.0;
    static const double kSpecial[32] = {
        std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN(),
        std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
        1e38, -1e38, std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(),
        1e300, -1e300, std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
        std::numeric_limits<double>::denorm_min(), -0.0, 0.0, 1e-300,
        1e6, -1e6, 1e9, -1e9, 3e9, -3e9, 1e15, -1e15,
        1e20, -1e20, 2147483648.0, -2147483649.0, 0.02, 0.04, 0.2, 0.4};
    return kSpecial[tag - 0xE0] + (tag >= 0xFC ? raw / 16384.0 : 0.0);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  static const double kResolutions[4] = {0.04, 0.05, 0.1, 0.03};
  const std::uint8_t setup = in.byte();
  nbv::map::MapConfig config;
  config.resolution_m = kResolutions[setup & 3];
  config.threads = 1;
  if (setup & 4) config.max_range_m = 0.05 + 0.05 * (in.byte() % 16);
  if (setup & 8) config.absurd_range_m = 0.1 + 0.1 * (in.byte() % 32);
  // Bit 7: a mode byte follows: bit 0 far_points drop, bit 1 discretize, bit 2 no-return rays.
  const std::uint8_t mode = (setup & 128) ? in.byte() : 0;
  config.far_points = (mode & 1) ? "drop" : "carve";
  config.discretize = (mode & 2) != 0;
  // The volume: 0.2-0.5 m sides, placed off the grid's origin by a fuzzed offset.
  const double off = (setup & 16) ? (in.byte() - 128) / 256.0 : 0.0;
  const double side = 0.2 + 0.1 * ((setup >> 5) & 3);
  const nbv::Aabb volume{nbv::Vec3(off, -side / 2, 0.0), nbv::Vec3(off + side, side / 2, side)};
  const nbv::Vec3 centre = volume.center();

  nbv::map::MapConfig fast_config = config, octo_config = config;
  fast_config.backend = "fast";
  octo_config.backend = "octomap";
  const auto fast = nbv::map::makeOccupancyMap(fast_config, volume);
  const auto octo = nbv::map::makeOccupancyMap(octo_config, volume);

  for (int scan = 0; scan < 8 && !in.done(); ++scan) {
    nbv::PointCloud cloud;
    for (int a = 0; a < 3; ++a) cloud.origin_W[a] = in.coord(centre[a]);
    const int n = in.byte();
    for (int i = 0; i < n && !in.done(); ++i) {
      nbv::Vec3f p;
      for (int a = 0; a < 3; ++a) p[a] = static_cast<float>(in.coord(centre[a]));
      cloud.points_W.push_back(p);
    }
    const int nr = (mode & 4) ? in.byte() : 0;
    for (int i = 0; i < nr && !in.done(); ++i) {
      nbv::Vec3f p;
      for (int a = 0; a < 3; ++a) p[a] = static_cast<float>(in.coord(centre[a]));
      cloud.no_return_W.push_back(p);
    }
    bool fast_ok = true, octo_ok = true;
    try {
      fast->integrate(cloud);
    } catch (const nbv::InputError&) {
      fast_ok = false;
    }
    try {
      octo->integrate(cloud);
    } catch (const nbv::InputError&) {
      octo_ok = false;
    }
    if (fast_ok != octo_ok) {
      std::fprintf(stderr, "scan %d: fast %s, octomap %s\n", scan, fast_ok ? "accepted" : "rejected",
                   octo_ok ? "accepted" : "rejected");
      std::abort();
    }
    const auto& a = fast->explorationStates();
    const auto& b = octo->explorationStates();
    if (a.size() != b.size()) {
      std::fprintf(stderr, "exploration grids differ: %zu vs %zu voxels\n", a.size(), b.size());
      std::abort();
    }
    const nbv::map::VoxelGrid& g = fast->explorationGrid();
    for (std::size_t v = 0; v < a.size(); ++v) {
      if (a[v] != b[v]) {
        std::fprintf(stderr, "scan %d: voxel %zu: fast %d, octomap %d\n", scan, v, int(a[v]), int(b[v]));
        std::abort();
      }
      const auto la = fast->logOdds(g.fromLinear(v)), lb = octo->logOdds(g.fromLinear(v));
      if (la != lb) {
        std::fprintf(stderr, "scan %d: voxel %zu: log-odds fast %g, octomap %g\n", scan, v, la ? double(*la) : -99.0,
                     lb ? double(*lb) : -99.0);
        std::abort();
      }
    }
  }
  return 0;
}
