#include "nbv/map/occupancy_map.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <sstream>

#include "internal.hpp"
#include "nbv/core/error.hpp"

namespace nbv::map {

const char* toString(VoxelState s) {
  switch (s) {
    case VoxelState::Unknown: return "unknown";
    case VoxelState::Free: return "free";
    case VoxelState::Occupied: return "occupied";
  }
  return "?";
}

VoxelGrid VoxelGrid::covering(const Aabb& box, double resolution_m) {
  // Voxel k's centre is (k + 0.5) * res; keep every k whose centre lies in [min, max].
  VoxelGrid g;
  g.resolution_m = resolution_m;
  for (int a = 0; a < 3; ++a) {
    const int lo = static_cast<int>(std::ceil(box.min[a] / resolution_m - 0.5));
    const int hi = static_cast<int>(std::floor(box.max[a] / resolution_m - 0.5));
    g.min_index[a] = lo;
    g.dims[a] = std::max(0, hi - lo + 1);
  }
  return g;
}

namespace {
std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

void MapConfig::validate(const std::string& where) const { config::validate(*this, where); }

MapConfig loadMapConfig(const YamlReader& r) { return config::load<MapConfig>(r); }

std::optional<std::string> resolutionProblem(const MapConfig& config, const Aabb& exploration_volume) {
  const Aabb filter_volume = exploration_volume.scaledAboutCenter(config.filter_scale);
  const auto size = [](const Aabb& b) {
    const Vec3 d = b.size();
    return num(d.x()) + " x " + num(d.y()) + " x " + num(d.z()) + " m";
  };
  if (VoxelGrid::covering(exploration_volume, config.resolution_m).count() == 0)
    return config::num(config.resolution_m) + " m is too coarse: the exploration_volume (" + size(exploration_volume) +
           ") holds no voxel centre at this resolution";
  if (const std::size_t n = VoxelGrid::covering(filter_volume, config.resolution_m).count(); n > (std::size_t(1) << 31))
    return config::num(config.resolution_m) + " m is too fine: the point-cloud filter volume (" + size(filter_volume) +
           ", exploration_volume x map.filter_scale " + config::num(config.filter_scale) + ") would need " +
           std::to_string(n) + " voxels (max 2^31)";
  return std::nullopt;
}

OccupancyMap::OccupancyMap(const MapConfig& config, const Aabb& exploration_volume)
    : config_(config), exploration_volume_(exploration_volume) {
  config_.validate("map config");
  const Vec3 s = exploration_volume.size();
  if (!exploration_volume.min.allFinite() || !exploration_volume.max.allFinite() || (s.array() <= 0.0).any())
    throw InputError("", "exploration_volume", "must be a non-empty finite box");
  if (auto problem = resolutionProblem(config_, exploration_volume_)) throw InputError("", "map.resolution_m", *problem);
  filter_volume_ = exploration_volume.scaledAboutCenter(config_.filter_scale);
  exploration_grid_ = VoxelGrid::covering(exploration_volume_, config_.resolution_m);
  filter_grid_ = VoxelGrid::covering(filter_volume_, config_.resolution_m);
}

std::string OccupancyMap::gridSnapWarning() const {
  // Printed to 6 significant digits (num): a face computed as index x resolution reads 0.7, not
  // 0.7000000000000001.
  const Aabb grid = explorationGridBox();
  // A box is "whole voxels" when its faces lie on voxel faces up to rounding of the decimal input.
  const double tol = 1e-6 * config_.resolution_m;
  if (((grid.min - exploration_volume_.min).cwiseAbs().array() <= tol).all() &&
      ((grid.max - exploration_volume_.max).cwiseAbs().array() <= tol).all())
    return {};
  const auto text = [](const Aabb& b) {
    std::ostringstream s;
    s << "[" << num(b.min.x()) << ", " << num(b.min.y()) << ", " << num(b.min.z()) << "] .. ["
      << num(b.max.x()) << ", " << num(b.max.y()) << ", " << num(b.max.z()) << "]";
    return s.str();
  };
  return "exploration_volume " + text(exploration_volume_) + " (" + num(exploration_volume_.volume()) +
         " m^3) is not whole voxels of map.resolution_m " + num(config_.resolution_m) +
         " m on the world grid: the map explores the voxels whose centres lie in it, the box " + text(grid) + " (" +
         num(grid.volume()) + " m^3), and measures volumes and coverage on that box";
}

VoxelIndex OccupancyMap::tileDims() const {
  const VoxelIndex& d = filter_grid_.dims;
  return VoxelIndex((d.x() + kTileSide - 1) / kTileSide, (d.y() + kTileSide - 1) / kTileSide,
                    (d.z() + kTileSide - 1) / kTileSide);
}

std::size_t OccupancyMap::tileCount() const {
  const VoxelIndex t = tileDims();
  return std::size_t(t.x()) * std::size_t(t.y()) * std::size_t(t.z());
}

void OccupancyMap::statesOfLogOdds(const float* log_odds, std::size_t n, VoxelState* out) const {
  const detail::LogOddsParams lo(config_);
  for (std::size_t i = 0; i < n; ++i) out[i] = std::isnan(log_odds[i]) ? VoxelState::Unknown : lo.classify(log_odds[i]);
}

void OccupancyMap::tiles(std::uint64_t /*since*/, const std::function<void(std::uint32_t, const float*)>& f) const {
  // Without change tracking: every tile with a known voxel, read voxel by voxel.
  const VoxelIndex td = tileDims(), dims = filter_grid_.dims;
  float lo[kTileVoxels];
  std::uint32_t t = 0;
  for (int tz = 0; tz < td.z(); ++tz)
    for (int ty = 0; ty < td.y(); ++ty)
      for (int tx = 0; tx < td.x(); ++tx, ++t) {
        bool any = false;
        for (std::size_t o = 0; o < kTileVoxels; ++o) {
          const VoxelIndex l(tx * kTileSide + int(o & 7), ty * kTileSide + int((o >> 3) & 7), tz * kTileSide + int(o >> 6));
          lo[o] = std::numeric_limits<float>::quiet_NaN();
          if ((l.array() >= dims.array()).any()) continue;
          if (const auto v = logOdds(filter_grid_.min_index + l)) lo[o] = *v, any = true;
        }
        if (any) f(t, lo);
      }
}

MapTileLoader::MapTileLoader(const MapConfig& config, const Aabb& exploration_volume) {
  config.validate("map config");
  map_ = config.backend == "octomap" ? std::unique_ptr<OccupancyMap>(detail::makeOctomapBackend(config, exploration_volume))
                                     : std::unique_ptr<OccupancyMap>(detail::makeFastBackend(config, exploration_volume));
}

MapTileLoader::~MapTileLoader() = default;

std::size_t MapTileLoader::tileCount() const { return map_->tileCount(); }

void MapTileLoader::setTile(std::uint32_t tile, const float* log_odds) {
  if (tile >= map_->tileCount()) throw std::out_of_range("tile " + std::to_string(tile) + " beyond the grid's " +
                                                         std::to_string(map_->tileCount()));
  auto& m = static_cast<detail::MapBackend&>(*map_);
  const VoxelIndex td = m.tileDims(), dims = m.filterGrid().dims;
  const int tx = int(tile % std::uint32_t(td.x())), ty = int(tile / std::uint32_t(td.x()) % std::uint32_t(td.y())),
            tz = int(tile / (std::uint32_t(td.x()) * std::uint32_t(td.y())));
  for (std::size_t o = 0; o < OccupancyMap::kTileVoxels; ++o) {
    const VoxelIndex l(tx * OccupancyMap::kTileSide + int(o & 7), ty * OccupancyMap::kTileSide + int((o >> 3) & 7),
                       tz * OccupancyMap::kTileSide + int(o >> 6));
    if ((l.array() >= dims.array()).any()) continue;
    const VoxelIndex idx = m.filterGrid().min_index + l;
    if (std::isnan(log_odds[o])) m.unloadVoxel(idx);
    else m.loadVoxel(idx, log_odds[o]);
  }
}

std::unique_ptr<OccupancyMap> MapTileLoader::finish() {
  if (!map_) throw std::logic_error("MapTileLoader::finish called twice");
  static_cast<detail::MapBackend&>(*map_).finishLoad();
  return std::move(map_);
}

std::vector<VoxelIndex> OccupancyMap::unknownVoxels() const {
  std::vector<VoxelIndex> out;
  unknownVoxels(out);
  return out;
}

void OccupancyMap::unknownVoxels(std::vector<VoxelIndex>& out) const {
  const auto& st = explorationStates();
  const VoxelGrid& g = exploration_grid_;
  out.clear();
  // Nested loops instead of fromLinear: no divisions per voxel.
  std::size_t i = 0;
  for (int z = 0; z < g.dims.z(); ++z)
    for (int y = 0; y < g.dims.y(); ++y)
      for (int x = 0; x < g.dims.x(); ++x, ++i)
        if (st[i] == VoxelState::Unknown) out.emplace_back(g.min_index + VoxelIndex(x, y, z));
}

VolumeStats OccupancyMap::stats() const {
  VolumeStats v;
  const auto& st = explorationStates();
  v.voxels = st.size();
  v.voxel_volume_m3 = exploration_grid_.voxelVolume();
  for (VoxelState s : st) {
    if (s == VoxelState::Unknown) ++v.unknown;
    else if (s == VoxelState::Free) ++v.free;
    else ++v.occupied;
  }
  return v;
}

void OccupancyMap::exportOccupiedPly(const std::string& path) const {
  std::vector<Vec3f> pts;
  const VoxelState* dense = denseFilterStates();
  for (std::size_t i = 0; i < filter_grid_.count(); ++i) {
    const VoxelIndex idx = filter_grid_.fromLinear(i);
    const VoxelState s = dense ? dense[i] : state(idx);
    if (s == VoxelState::Occupied) pts.push_back(filter_grid_.center(idx).cast<float>());
  }
  writePlyPoints(path, pts);
}

namespace detail {

PreparedScan prepareScan(const PointCloud& cloud, const MapConfig& config, const Aabb& filter_volume) {
  PreparedScan scan;
  prepareScan(cloud, config, filter_volume, scan);
  return scan;
}

void prepareScan(const PointCloud& cloud, const MapConfig& config, const Aabb& filter_volume, PreparedScan& scan) {
  scan.xyz.clear();
  scan.free_xyz.clear();
  scan.stats = IntegrationStats{};
  const Vec3& o = cloud.origin_W;
  if (!o.allFinite()) {
    std::ostringstream s;
    s << "sensor origin is not finite (" << o.transpose() << ")";
    throw InputError("", "cloud.origin_W", s.str());
  }
  // OctoMap works on float points; the origin is converted first so both backends see the same.
  for (int a = 0; a < 3; ++a) scan.origin[a] = static_cast<float>(o[a]);
  const Vec3 of(scan.origin[0], scan.origin[1], scan.origin[2]);
  // A camera may legitimately be outside the filter volume (the arm swings behind its base): its
  // rays still carve the volume, as in OctoMap. An origin farther than absurd_range_m from the
  // filter volume is a broken transform, not a pose.
  const Vec3 nearest = of.cwiseMax(filter_volume.min).cwiseMin(filter_volume.max);
  if ((of - nearest).norm() > config.absurd_range_m) {
    std::ostringstream s;
    s << "sensor origin (" << o.transpose() << ") is more than absurd_range_m = " << config.absurd_range_m
      << " m from the point-cloud filter volume [" << filter_volume.min.transpose() << "] .. ["
      << filter_volume.max.transpose() << "]";
    throw InputError("", "cloud.origin_W", s.str());
  }
  IntegrationStats& st = scan.stats;
  st.points_in = cloud.size();
  st.no_return_in = cloud.no_return_W.size();
  scan.xyz.reserve(cloud.size() * 3);
  const double absurd_sq = config.absurd_range_m * config.absurd_range_m;
  const double maxr = config.max_range_m ? *config.max_range_m : -1.0;
  const bool carve = config.far_points == "carve";
  auto valid = [&](const Vec3f& p) {
    return p.allFinite() && (p.cast<double>() - of).squaredNorm() <= absurd_sq;
  };
  // Whether a free-only ray to p crosses the filter volume at all (only fails for an origin
  // outside it); tested on the given point, so the counts do not depend on discretize.
  // (Always true from an origin inside it: no slab test per point then.)
  const bool origin_inside = filter_volume.contains(of);
  auto crosses = [&](const Vec3f& p) {
    double t0 = 0, t1 = 0;
    return origin_inside || segmentInBox(scan.origin, p.data(), filter_volume, t0, t1);
  };
  for (const Vec3f& p : cloud.points_W) {
    if (!valid(p)) {
      ++st.dropped_invalid;
      continue;
    }
    const Vec3 pd = p.cast<double>();
    if (!filter_volume.contains(pd)) {
      if (carve && crosses(p)) {
        ++st.far_points_carved;
        scan.free_xyz.insert(scan.free_xyz.end(), {p.x(), p.y(), p.z()});
      } else {
        ++st.dropped_outside_filter;
      }
      continue;
    }
    if (maxr >= 0.0 && octoNorm(p.x() - scan.origin[0], p.y() - scan.origin[1], p.z() - scan.origin[2]) > maxr)
      ++st.truncated_max_range;
    scan.xyz.push_back(p.x());
    scan.xyz.push_back(p.y());
    scan.xyz.push_back(p.z());
  }
  for (const Vec3f& p : cloud.no_return_W) {
    if (!valid(p)) {
      ++st.dropped_invalid;
      continue;
    }
    if (!crosses(p)) continue;  // never reaches the filter volume: nothing to free
    ++st.no_return_used;
    scan.free_xyz.insert(scan.free_xyz.end(), {p.x(), p.y(), p.z()});
  }
  st.points_used = scan.size();
  if (st.dropped_invalid > 0)
    spdlog::warn("map: dropped {} of {} points and no-return rays of a scan as invalid (NaN, infinite or farther than {} m)",
                 st.dropped_invalid, st.points_in + st.no_return_in, config.absurd_range_m);
}

bool segmentInBox(const float o[3], const float p[3], const Aabb& box, double& t0, double& t1) {
  t0 = 0.0;
  t1 = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double oa = o[a], d = double(p[a]) - oa;
    if (d == 0.0) {
      if (oa < box.min[a] || oa > box.max[a]) return false;
      continue;
    }
    double ta = (box.min[a] - oa) / d, tb = (box.max[a] - oa) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

Aabb freeRayBox(const VoxelGrid& g) {
  const double r = g.resolution_m;
  Aabb box;
  for (int a = 0; a < 3; ++a) {
    box.min[a] = (double(g.min_index[a]) - 0.5) * r;
    box.max[a] = (double(g.min_index[a] + g.dims[a]) + 0.5) * r;
  }
  return box;
}

void cutFreeRays(PreparedScan& scan, const MapConfig& config, const Aabb& box) {
  const float* o = scan.origin;
  const double maxr = config.max_range_m ? *config.max_range_m : -1.0;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < scan.freeSize(); ++i) {
    const float* p = &scan.free_xyz[3 * i];
    double t0 = 0, t1 = 0;
    if (!segmentInBox(o, p, box, t0, t1)) continue;
    const double d[3] = {double(p[0]) - o[0], double(p[1]) - o[1], double(p[2]) - o[2]};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (maxr >= 0.0 && len * t1 > maxr) {
      t1 = maxr / len;
      ++scan.stats.truncated_max_range;
    }
    float e[3];
    for (int a = 0; a < 3; ++a) e[a] = static_cast<float>(double(o[a]) + d[a] * t1);
    for (int a = 0; a < 3; ++a) scan.free_xyz[3 * kept + a] = e[a];
    ++kept;
  }
  scan.free_xyz.resize(3 * kept);
}

bool isBinaryOctreePath(const std::string& path) {
  const auto dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  if (ext == "bt") return true;
  if (ext == "ot") return false;
  throw InputError(path, "", "unknown map file extension '" + ext + "' (expected .bt or .ot)");
}

}  // namespace detail

std::unique_ptr<OccupancyMap> makeOccupancyMap(const MapConfig& config, const Aabb& exploration_volume) {
  config.validate("map config");
  if (config.backend == "octomap") return detail::makeOctomapBackend(config, exploration_volume);
  return detail::makeFastBackend(config, exploration_volume);
}

}  // namespace nbv::map
