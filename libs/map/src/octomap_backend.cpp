// The reference backend: octomap::OcTree with insertPointCloud (discretize = map.discretize).
#include <octomap/OcTree.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "internal.hpp"
#include "octree_keys.hpp"
#include "nbv/core/atomic_file.hpp"
#include "nbv/core/error.hpp"

namespace nbv::map::detail {
namespace {


void configureTree(octomap::OcTree& t, const MapConfig& c) {
  t.setProbHit(c.prob_hit);
  t.setProbMiss(c.prob_miss);
  t.setClampingThresMin(c.clamp_min);
  t.setClampingThresMax(c.clamp_max);
  t.setOccupancyThres(c.occupancy_threshold);
}

void writeTree(octomap::OcTree& tree, const std::string& path) {
  const bool binary = isBinaryOctreePath(path);
  // Into memory, then one atomic write: a failed or killed save leaves the old file (or none) and
  // no temporary, and a full disk is an IoError naming the file and the cause.
  std::ostringstream out(std::ios::binary);
  // Both headers print the resolution with the stream's precision: all digits, so the file reads
  // back at exactly the configured resolution_m (6 digits made 0.1000004 unreadable).
  out.precision(17);
  // writeBinary converts to max likelihood and prunes: callers pass a tree they may modify.
  bool ok = false;
  if (binary) {
    // OcTree::writeBinary, spelled out: its writeBinaryConst prints " done." on stderr, and a
    // library must not write to the terminal (`nbv explore --quiet` promises errors only).
    tree.toMaxLikelihood();
    tree.prune();
    out << "# Octomap OcTree binary file\n# (feel free to add / change comments, but leave the first line as it is!)\n#\n";
    out << "id " << tree.getTreeType() << "\n";
    out << "size " << tree.size() << "\n";
    out << "res " << tree.getResolution() << "\n";
    out << "data\n";
    tree.writeBinaryData(out);
    ok = static_cast<bool>(out);
  } else {
    ok = tree.write(out);
  }
  if (!ok || !out) throw std::runtime_error(path + ": OctoMap could not serialise the tree");
  writeFileAtomically(path, out.str());
}

class OctomapMap final : public MapBackend {
 public:
  OctomapMap(const MapConfig& config, const Aabb& volume)
      : MapBackend(config, volume), tree_(config.resolution_m), expl_states_(exploration_grid_.count()) {
    configureTree(tree_, config_);
    tree_.enableChangeDetection(true);
  }

  IntegrationStats integrate(const PointCloud& cloud) override {
    if (!cloud.hasRays()) return IntegrationStats{};
    PreparedScan scan = prepareScan(cloud, config_, filter_volume_);
    if (scan.size() == 0 && scan.freeSize() == 0) return scan.stats;
    octomap::Pointcloud pc;
    pc.reserve(scan.size());
    for (std::size_t i = 0; i < scan.size(); ++i)
      pc.push_back(scan.xyz[3 * i], scan.xyz[3 * i + 1], scan.xyz[3 * i + 2]);
    const octomap::point3d origin(scan.origin[0], scan.origin[1], scan.origin[2]);
    const double maxr = config_.max_range_m ? *config_.max_range_m : -1.0;
    if (scan.freeSize() == 0) {
      // No free-only ray: OctoMap's own insertPointCloud, untouched.
      tree_.insertPointCloud(pc, origin, maxr, false, config_.discretize);
      refreshChanged();
      return scan.stats;
    }
    // insertPointCloud spelled out (OccupancyOcTreeBase.hxx), with the free-only rays added to its
    // free set: computeUpdate / computeDiscreteUpdate on the points (disjoint sets), then each
    // free-only ray's computeRayKeys without the keys of this scan's endpoints, then one update
    // per key, free first, as insertPointCloud does.
    octomap::KeySet free_cells, occupied_cells;
    if (pc.size() > 0) {
      if (config_.discretize) tree_.computeDiscreteUpdate(pc, origin, free_cells, occupied_cells, maxr);
      else tree_.computeUpdate(pc, origin, free_cells, occupied_cells, maxr);
    }
    prepareFreeRays(scan);
    octomap::KeyRay ray;
    for (std::size_t i = 0; i < scan.freeSize(); ++i) {
      const float* e = &scan.free_xyz[3 * i];
      if (!tree_.computeRayKeys(origin, octomap::point3d(e[0], e[1], e[2]), ray)) continue;
      for (const octomap::OcTreeKey& k : ray)
        if (occupied_cells.find(k) == occupied_cells.end()) free_cells.insert(k);
    }
    for (const octomap::OcTreeKey& k : free_cells) tree_.updateNode(k, false, false);
    for (const octomap::OcTreeKey& k : occupied_cells) tree_.updateNode(k, true, false);
    refreshChanged();
    return scan.stats;
  }

  /// The rays integrate() walks for `cloud` and the keys computeRayKeys gives them (countOctomapWalk).
  WalkCount countWalk(const PointCloud& cloud) const {
    PreparedScan scan = prepareScan(cloud, config_, filter_volume_);
    const octomap::point3d origin(scan.origin[0], scan.origin[1], scan.origin[2]);
    const double maxr = config_.max_range_m ? *config_.max_range_m : -1.0;
    WalkCount w;
    octomap::KeyRay ray;
    // computeUpdate's rays (after computeDiscreteUpdate's one point per endpoint key), cut at max range.
    octomap::KeySet ends;
    for (std::size_t i = 0; i < scan.size(); ++i) {
      octomap::point3d p(scan.xyz[3 * i], scan.xyz[3 * i + 1], scan.xyz[3 * i + 2]);
      if (config_.discretize) {
        const octomap::OcTreeKey k = tree_.coordToKey(p);
        if (!ends.insert(k).second) continue;
        p = tree_.keyToCoord(k);
      }
      if (maxr >= 0 && (p - origin).norm() > maxr) p = origin + (p - origin).normalized() * float(maxr);
      if (!tree_.computeRayKeys(origin, p, ray)) continue;
      ++w.point_rays;
      w.point_keys += ray.size();
    }
    prepareFreeRays(scan);
    for (std::size_t i = 0; i < scan.freeSize(); ++i) {
      const float* e = &scan.free_xyz[3 * i];
      if (!tree_.computeRayKeys(origin, octomap::point3d(e[0], e[1], e[2]), ray)) continue;
      ++w.free_rays;
      w.free_keys += ray.size();
    }
    return w;
  }

  VoxelState state(const VoxelIndex& idx) const override {
    if (!filter_grid_.contains(idx)) return VoxelState::Unknown;
    const octomap::OcTreeNode* n = tree_.search(toKey(idx, key_offset_));
    if (!n) return VoxelState::Unknown;
    return tree_.isNodeOccupied(n) ? VoxelState::Occupied : VoxelState::Free;
  }

  std::optional<float> logOdds(const VoxelIndex& idx) const override {
    if (!filter_grid_.contains(idx)) return std::nullopt;
    const octomap::OcTreeNode* n = tree_.search(toKey(idx, key_offset_));
    if (!n) return std::nullopt;
    return n->getLogOdds();
  }

  const std::vector<VoxelState>& explorationStates() const override { return expl_states_; }

  void save(const std::string& path) const override {
    isBinaryOctreePath(path);
    octomap::OcTree copy(tree_);
    writeTree(copy, path);
  }

  std::string backendName() const override { return "octomap"; }

  void clear() override {
    tree_.clear();
    tree_.resetChangeDetection();
    std::fill(expl_states_.begin(), expl_states_.end(), VoxelState::Unknown);
  }

  void loadVoxel(const VoxelIndex& idx, float log_odds) override {
    if (!filter_grid_.contains(idx)) return;
    tree_.setNodeValue(toKey(idx, key_offset_), log_odds, true);
  }

  void unloadVoxel(const VoxelIndex& idx) override {
    if (filter_grid_.contains(idx)) tree_.deleteNode(toKey(idx, key_offset_));
  }

  void finishLoad() override {
    tree_.updateInnerOccupancy();
    tree_.prune();
    tree_.resetChangeDetection();
    const VoxelGrid& g = exploration_grid_;
    for (std::size_t i = 0; i < g.count(); ++i) expl_states_[i] = state(g.fromLinear(i));
  }

 private:
  /// The free-only rays as integrate() walks them: with discretize, computeDiscreteUpdate's rule
  /// among themselves (the first end of each key, moved to keyToCoord of that key); then cut like
  /// any free-only ray.
  void prepareFreeRays(PreparedScan& scan) const {
    if (config_.discretize) {
      octomap::KeySet ends;
      std::size_t kept = 0;
      for (std::size_t i = 0; i < scan.freeSize(); ++i) {
        const float* p = &scan.free_xyz[3 * i];
        const octomap::OcTreeKey k = tree_.coordToKey(octomap::point3d(p[0], p[1], p[2]));
        if (!ends.insert(k).second) continue;
        const octomap::point3d c = tree_.keyToCoord(k);
        for (int a = 0; a < 3; ++a) scan.free_xyz[3 * kept + a] = c(a);
        ++kept;
      }
      scan.free_xyz.resize(3 * kept);
    }
    cutFreeRays(scan, config_, freeRayBox(filter_grid_));
  }
  // Change detection reports every leaf created or flipped by the last scan, so the exploration
  // cache is refreshed without enumerating the whole volume.
  void refreshChanged() {
    for (auto it = tree_.changedKeysBegin(); it != tree_.changedKeysEnd(); ++it) {
      const octomap::OcTreeKey& k = it->first;
      const VoxelIndex idx = toIndex(k, key_offset_);
      if (exploration_grid_.contains(idx)) expl_states_[exploration_grid_.linear(idx)] = state(idx);
    }
    tree_.resetChangeDetection();
  }

  octomap::OcTree tree_;
  int key_offset_ = keyOffset(tree_);  // after tree_: members initialise in declaration order
  std::vector<VoxelState> expl_states_;
};

}  // namespace

std::unique_ptr<MapBackend> makeOctomapBackend(const MapConfig& config, const Aabb& exploration_volume) {
  return std::make_unique<OctomapMap>(config, exploration_volume);
}

WalkCount countOctomapWalk(const PointCloud& cloud, const MapConfig& config, const Aabb& exploration_volume) {
  return OctomapMap(config, exploration_volume).countWalk(cloud);
}

void writeVoxelsAsOctree(const KnownVoxels& known, const MapConfig& config, const std::string& path) {
  isBinaryOctreePath(path);
  octomap::OcTree tree(config.resolution_m);
  configureTree(tree, config);
  const int offset = keyOffset(tree);
  known([&](const VoxelIndex& idx, float lo) { tree.setNodeValue(toKey(idx, offset), lo, true); });
  tree.updateInnerOccupancy();
  tree.prune();
  writeTree(tree, path);
}

}  // namespace nbv::map::detail
