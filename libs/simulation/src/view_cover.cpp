#include "nbv/simulation/view_cover.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <stdexcept>

#include "nbv/core/error.hpp"
#include "nbv/core/rng.hpp"

namespace nbv::simulation {

ViewCover greedyViewCover(const std::vector<VoxelSet>& views, const VoxelSet& start, std::size_t universe,
                          double target) {
  ViewCover c;
  c.observable = universe;
  c.poses = views.size();
  std::vector<std::uint8_t> covered(universe, 0);
  std::size_t n_covered = 0;
  auto check = [&](const VoxelSet& s) {
    for (std::uint32_t v : s)
      if (v >= universe) throw std::logic_error("greedyViewCover: voxel index outside the universe");
  };
  check(start);
  for (const VoxelSet& s : views) check(s);
  auto cover = [&](const VoxelSet& s) {
    for (std::uint32_t v : s) {
      n_covered += !covered[v];
      covered[v] = 1;
    }
  };
  cover(start);
  if (universe == 0) return c;
  c.start_fraction = double(n_covered) / double(universe);
  const auto needed = static_cast<std::size_t>(std::ceil(target * double(universe) - 1e-9));
  auto gainOf = [&](const VoxelSet& s) {
    std::size_t g = 0;
    for (std::uint32_t v : s) g += !covered[v];
    return g;
  };

  // Lower bound: the largest gains over the start frame, as if no two views shared a voxel.
  {
    std::vector<std::size_t> gains(views.size());
    for (std::size_t i = 0; i < views.size(); ++i) gains[i] = gainOf(views[i]);
    std::sort(gains.begin(), gains.end(), std::greater<>());
    std::size_t sum = n_covered;
    int k = 0;
    while (sum < needed && k < static_cast<int>(gains.size())) sum += gains[k++];
    if (sum >= needed) c.lower_bound = k;
  }

  // Lazy greedy: a view's gain only falls as voxels are covered, so a stale gain is an upper bound
  // and the top of the heap is re-counted until its count is current (Minoux's accelerated greedy).
  using Entry = std::pair<std::size_t, std::size_t>;  // gain, view index; more gain, then lower index first
  auto worse = [](const Entry& a, const Entry& b) { return a.first != b.first ? a.first < b.first : a.second > b.second; };
  std::priority_queue<Entry, std::vector<Entry>, decltype(worse)> heap(worse);
  for (std::size_t i = 0; i < views.size(); ++i) heap.push({gainOf(views[i]), i});
  while (n_covered < needed && !heap.empty()) {
    const Entry top = heap.top();
    heap.pop();
    const Entry now{gainOf(views[top.second]), top.second};
    if (now.first == 0) continue;  // adds nothing any more; others may still
    if (!heap.empty() && worse(now, heap.top())) {
      heap.push(now);
      continue;
    }
    cover(views[top.second]);
    c.chosen.push_back(top.second);
    c.fraction.push_back(double(n_covered) / double(universe));
  }
  if (n_covered >= needed) c.greedy_views = static_cast<int>(c.chosen.size());
  return c;
}

namespace {

/// The voxels one frame makes known in `m` cleared, as exploration-grid linear indices.
VoxelSet knownBy(const PointCloud& frame, map::OccupancyMap& m) {
  m.clear();
  m.integrate(frame);
  const auto& states = m.explorationStates();
  VoxelSet s;
  for (std::size_t i = 0; i < states.size(); ++i)
    if (states[i] != map::VoxelState::Unknown) s.push_back(static_cast<std::uint32_t>(i));
  return s;
}

}  // namespace

ViewCover sceneViewCover(const SimWorld& world, double target, const std::vector<ArmView>& pool,
                         const std::function<bool()>& stop_requested) {
  const RunConfig& cfg = world.config();
  const Aabb& volume = world.scene().exploration_volume;
  const OracleSensing sensing = world.oracleSensing();
  const auto scratch = map::makeOccupancyMap(CoverageOracle::mapConfig(cfg.exploration.map), volume);
  // Each frame's known set as it comes: the frames themselves would take gigabytes.
  std::vector<VoxelSet> views;
  CoverageOracle::PoseObserver own_poses;
  if (pool.empty()) own_poses = [&](const Isometry3&, const PointCloud& frame) { views.push_back(knownBy(frame, *scratch)); };
  const CoverageOracle oracle =
      CoverageOracle::compute(world.caster(), world.robot(), world.judge(), cfg.exploration.camera,
                              cfg.exploration.map, volume, cfg.oracle, sensing, stop_requested, own_poses);

  const OracleCamera camera(world.caster(), world.robot(), cfg.exploration.camera, sensing, 0);
  Rng rng(cfg.oracle.seed);  // unused by a noiseless frame, but render() takes one
  auto sense = [&](const Isometry3& T_W_C, const VectorX& q) { return knownBy(camera.sense(T_W_C, q, rng), *scratch); };
  for (const ArmView& v : pool) {
    if (stop_requested && stop_requested()) throw Interrupted("interrupted while sensing the views to cover with");
    if (v.q.size() != world.robot().dof())
      throw std::invalid_argument("sceneViewCover: a view's joints do not match the robot's " +
                                  std::to_string(world.robot().dof()));
    views.push_back(sense(v.T_W_C, v.q));
  }
  VoxelSet start = sense(world.robot().cameraPose(world.startJoints()), world.startJoints());

  // Renumber by rank among the observable voxels (a frame knows no voxel the oracle does not).
  std::vector<std::uint32_t> rank(oracle.observable().size(), 0);
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < rank.size(); ++i)
    if (oracle.observable()[i]) rank[i] = next++;
  auto renumber = [&](VoxelSet& s) {
    VoxelSet r;
    r.reserve(s.size());
    for (std::uint32_t v : s)
      if (oracle.observable()[v]) r.push_back(rank[v]);
    s.swap(r);
  };
  for (VoxelSet& s : views) renumber(s);
  renumber(start);
  return greedyViewCover(views, start, oracle.observableCount(), target);
}

}  // namespace nbv::simulation
