// Capsule covers of URDF collision meshes; see mesh_cover.hpp.
#include "mesh_cover.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#include "nbv/core/error.hpp"
#include "nbv/robot/mesh_loader.hpp"
#include "nbv/robot/shape_geometry.hpp"
#include "nbv/core/path_checks.hpp"

namespace nbv::robot::detail {

namespace {

/// Added to every cover radius: the radius is the exact maximum distance, and the reference
/// (FCL on the mesh) must never find a vertex a rounding error outside it.
constexpr double kCoverSlack_m = 1e-9;
/// A further capsule must shrink the cover's volume at least this much to be worth its test.
constexpr double kVolumeGain = 0.8;

double capsuleVolume(const CollisionShape& c) {
  return M_PI * c.radius_m * c.radius_m * (c.length_m + 4.0 / 3.0 * c.radius_m);
}

/// Principal axes of the points (columns of the eigenvector matrix, largest variance last).
Mat3 principalAxes(const std::vector<Vec3>& p, const Vec3& mean) {
  Mat3 cov = Mat3::Zero();
  for (const Vec3& v : p) cov += (v - mean) * (v - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  return eig.eigenvectors();
}

/// The capsule along the points' main axis through their mean that contains them all: the radius
/// is the largest distance from the axis, and each end is pulled in as far as that radius allows.
CollisionShape fitCapsule(const std::vector<Vec3>& p) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& v : p) mean += v;
  mean /= static_cast<double>(p.size());
  const Vec3 d = principalAxes(p, mean).col(2).normalized();
  double r_max = 0;
  for (const Vec3& v : p) r_max = std::max(r_max, ((v - mean) - (v - mean).dot(d) * d).norm());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& v : p) {
    const double t = (v - mean).dot(d), r = ((v - mean) - t * d).norm();
    const double reach = std::sqrt(std::max(0.0, r_max * r_max - r * r));
    lo = std::min(lo, t + reach);
    hi = std::max(hi, t - reach);
  }
  if (lo > hi) lo = hi = 0.5 * (lo + hi);
  const Vec3 a = mean + lo * d, b = mean + hi * d;
  // The radius actually needed around this segment, computed exactly: the construction above is
  // a way to choose the segment, this is what makes the cover conservative.
  double r2 = 0;
  for (const Vec3& v : p) r2 = std::max(r2, geom::pointSegmentDistSq(v, a, b - a));
  CollisionShape c;
  c.type = CollisionShape::Type::Capsule;
  c.radius_m = std::sqrt(r2) + kCoverSlack_m;
  c.length_m = (b - a).norm();
  c.T_L_S = Isometry3::Identity();
  c.T_L_S.translation() = 0.5 * (a + b);
  c.T_L_S.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), d).toRotationMatrix();
  return c;
}

/// Capsules of the triangles split into k slabs of equal width along `axis` (by centroid).
std::vector<CollisionShape> slabCover(const std::vector<Vec3>& vertices, const std::vector<std::array<int, 3>>& tris,
                                      const Vec3& axis, int k) {
  std::vector<double> t(tris.size());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const auto& f = tris[i];
    t[i] = (vertices[static_cast<std::size_t>(f[0])] + vertices[static_cast<std::size_t>(f[1])] +
            vertices[static_cast<std::size_t>(f[2])])
               .dot(axis) /
           3.0;
    lo = std::min(lo, t[i]);
    hi = std::max(hi, t[i]);
  }
  std::vector<std::vector<Vec3>> groups(static_cast<std::size_t>(k));
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const int g = hi > lo ? std::min(k - 1, static_cast<int>((t[i] - lo) / (hi - lo) * k)) : 0;
    for (int c = 0; c < 3; ++c) groups[static_cast<std::size_t>(g)].push_back(vertices[static_cast<std::size_t>(tris[i][static_cast<std::size_t>(c)])]);
  }
  std::vector<CollisionShape> out;
  for (const auto& g : groups)
    if (!g.empty()) out.push_back(fitCapsule(g));
  return out;
}

double volume(const std::vector<CollisionShape>& cover) {
  double v = 0;
  for (const CollisionShape& c : cover) v += capsuleVolume(c);
  return v;
}

MeshLoader& registeredLoader() {
  static MeshLoader loader;
  return loader;
}
std::mutex& loaderMutex() {
  static std::mutex m;
  return m;
}

CoveredMesh readMesh(const std::string& mesh_file, const Vec3& scale, const std::string& urdf_file,
                     const std::string& field) {
  if (!isRegularFile(mesh_file))
    throw InputError(urdf_file, field, "mesh file not found: '" + mesh_file + "'");
  MeshLoader loader;
  {
    std::lock_guard<std::mutex> lock(loaderMutex());
    loader = registeredLoader();
  }
  if (!loader)
    throw InputError(urdf_file, field,
                     "mesh '" + mesh_file +
                         "' cannot be read: no mesh loader is registered (the engine reads no mesh format "
                         "itself; link nbv::robot_meshes and call nbv::robot_meshes::install())");
  MeshTriangles read = loader(mesh_file, urdf_file, field);
  CoveredMesh out;
  out.vertices.reserve(read.vertices.size());
  for (const Vec3& v : read.vertices) {
    const Vec3 p = v.cwiseProduct(scale);
    if (!p.allFinite())
      throw InputError(urdf_file, field, "mesh '" + mesh_file + "' has a vertex that is not finite");
    out.vertices.push_back(p);
  }
  const int n = static_cast<int>(out.vertices.size());
  for (const auto& t : read.triangles)
    for (int i : t)
      if (i < 0 || i >= n)
        throw InputError(urdf_file, field, "mesh '" + mesh_file + "' has a triangle index out of range");
  out.triangles = std::move(read.triangles);
  if (out.triangles.empty()) throw InputError(urdf_file, field, "mesh '" + mesh_file + "' contains no triangles");
  out.cover = coverCapsules(out.vertices, out.triangles);
  return out;
}

}  // namespace

std::vector<CollisionShape> coverCapsules(const std::vector<Vec3>& vertices,
                                          const std::vector<std::array<int, 3>>& triangles) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& v : vertices) mean += v;
  mean /= static_cast<double>(vertices.size());
  const Mat3 axes = principalAxes(vertices, mean);
  std::vector<CollisionShape> best = slabCover(vertices, triangles, axes.col(2), 1);
  double best_volume = volume(best);
  for (int k = 2; k <= kMaxCoverCapsules; ++k) {
    // Along each of the two main axes: an L-shaped link (a joint housing beside its tube) splits
    // along the second one.
    std::vector<CollisionShape> pick;
    double pick_volume = std::numeric_limits<double>::infinity();
    for (int a : {2, 1}) {
      std::vector<CollisionShape> c = slabCover(vertices, triangles, axes.col(a), k);
      const double v = volume(c);
      if (v < pick_volume) {
        pick_volume = v;
        pick = std::move(c);
      }
    }
    if (pick_volume < kVolumeGain * best_volume) {
      best = std::move(pick);
      best_volume = pick_volume;
    }
  }
  return best;
}

const CoveredMesh& readCoveredMesh(const std::string& mesh_file, const Vec3& scale, const std::string& urdf_file,
                                   const std::string& field) {
  using Key = std::tuple<std::string, std::uintmax_t, std::int64_t, double, double, double>;
  static std::mutex mutex;
  static std::map<Key, std::unique_ptr<const CoveredMesh>> cache;
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(mesh_file, ec);
  const auto mtime = std::filesystem::last_write_time(mesh_file, ec).time_since_epoch().count();
  const Key key{mesh_file, ec ? 0 : size, ec ? 0 : static_cast<std::int64_t>(mtime), scale.x(), scale.y(), scale.z()};
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(key);
  if (it == cache.end())
    it = cache.emplace(key, std::make_unique<const CoveredMesh>(readMesh(mesh_file, scale, urdf_file, field))).first;
  return *it->second;
}

}  // namespace nbv::robot::detail

namespace nbv::robot {

void setMeshLoader(MeshLoader loader) {
  std::lock_guard<std::mutex> lock(detail::loaderMutex());
  detail::registeredLoader() = std::move(loader);
}

bool hasMeshLoader() {
  std::lock_guard<std::mutex> lock(detail::loaderMutex());
  return static_cast<bool>(detail::registeredLoader());
}

}  // namespace nbv::robot
