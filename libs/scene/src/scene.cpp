#include "nbv/scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "mesh_io.hpp"
#include "nbv/core/data_path.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/yaml.hpp"
#include "primitives.hpp"
#include "nbv/core/path_checks.hpp"

namespace nbv::scene {

namespace fs = std::filesystem;

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr double kQuatTolerance = 1e-3;

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string vecText(const Vec3& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

/// position [x, y, z] (default origin) and either rpy_deg [roll, pitch, yaw] (fixed axes X, Y, Z
/// as in URDF: R = Rz(yaw) Ry(pitch) Rx(roll)) or quaternion [qw, qx, qy, qz] (unit).
Isometry3 readPose(const YamlReader& r) {
  const Vec3 p = r.getVec3("position", Vec3::Zero());
  if (r.has("rpy_deg") && r.has("quaternion"))
    r.fail("quaternion", "give either rpy_deg or quaternion, not both");
  Quat q = Quat::Identity();
  if (r.has("rpy_deg")) {
    const Vec3 rpy = r.requireVec3("rpy_deg") * kDegToRad;
    q = Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
        Eigen::AngleAxisd(rpy.x(), Vec3::UnitX());
  } else if (r.has("quaternion")) {
    const auto v = r.requireDoubles("quaternion");
    if (v.size() != 4)
      r.fail("quaternion", "expected 4 numbers [qw, qx, qy, qz], got " + std::to_string(v.size()));
    q = Quat(v[0], v[1], v[2], v[3]);
    if (std::abs(q.norm() - 1.0) > kQuatTolerance)
      r.fail("quaternion", "must be a unit quaternion, norm is " + num(q.norm()));
  }
  return makeIsometry(p, q);
}

double requirePositive(const YamlReader& r, const std::string& key) {
  const double v = r.require<double>(key);
  if (!(v > 0)) r.fail(key, "must be > 0, got " + num(v));
  return v;
}

Vec3 requirePositiveVec3(const YamlReader& r, const std::string& key) {
  const Vec3 v = r.requireVec3(key);
  if (!(v.array() > 0).all()) r.fail(key, "all sizes must be > 0, got " + vecText(v));
  return v;
}

int getSegments(const YamlReader& r, int fallback) {
  const int s = r.get<int>("segments", fallback);
  if (s < 3 || s > 1024) r.fail("segments", "must be in [3, 1024], got " + std::to_string(s));
  return s;
}

const std::vector<std::string> kPoseKeys = {"position", "rpy_deg", "quaternion"};

std::vector<std::string> withPose(std::vector<std::string> keys) {
  keys.insert(keys.end(), kPoseKeys.begin(), kPoseKeys.end());
  keys.push_back("name");
  keys.push_back("type");
  return keys;
}

TriangleMesh readPrimitive(const YamlReader& r) {
  const std::string type = r.require<std::string>("type");
  TriangleMesh m;
  if (type == "box") {
    r.rejectUnknownKeys(withPose({"size_m"}));
    m = detail::makeBox(requirePositiveVec3(r, "size_m"));
  } else if (type == "cylinder") {
    r.rejectUnknownKeys(withPose({"radius_m", "height_m", "segments"}));
    m = detail::makeCylinder(requirePositive(r, "radius_m"), requirePositive(r, "height_m"),
                             getSegments(r, 32));
  } else if (type == "cone") {
    r.rejectUnknownKeys(withPose({"radius_m", "height_m", "segments"}));
    m = detail::makeCone(requirePositive(r, "radius_m"), requirePositive(r, "height_m"),
                         getSegments(r, 32));
  } else if (type == "sphere") {
    r.rejectUnknownKeys(withPose({"radius_m", "segments"}));
    m = detail::makeSphere(requirePositive(r, "radius_m"), getSegments(r, 24));
  } else if (type == "open_box") {
    r.rejectUnknownKeys(withPose({"size_m", "wall_thickness_m", "bottom_thickness_m"}));
    const Vec3 size = requirePositiveVec3(r, "size_m");
    const double wall = requirePositive(r, "wall_thickness_m");
    const double bottom = r.has("bottom_thickness_m") ? requirePositive(r, "bottom_thickness_m") : wall;
    if (2 * wall >= std::min(size.x(), size.y()))
      r.fail("wall_thickness_m", "walls of " + num(wall) + " m leave no inside in a box of " + vecText(size));
    if (bottom >= size.z())
      r.fail("bottom_thickness_m", "floor of " + num(bottom) + " m fills the box height " + num(size.z()));
    m = detail::makeOpenBox(size, wall, bottom);
  } else if (type == "open_prism") {
    r.rejectUnknownKeys(withPose({"base_m", "height_m", "wall_thickness_m", "bottom_thickness_m"}));
    const std::vector<std::vector<double>> base = r.has("base_m") && r.isSequence("base_m")
                                                      ? r.requireDoubleRows("base_m")
                                                      : std::vector<std::vector<double>>{};
    if (base.size() < 3) r.fail("base_m", "expected a list of at least 3 [x, y] points");
    std::vector<Eigen::Vector2d> poly;
    for (std::size_t i = 0; i < base.size(); ++i) {
      if (base[i].size() != 2) r.fail("base_m[" + std::to_string(i) + "]", "expected [x, y]");
      poly.emplace_back(base[i][0], base[i][1]);
    }
    // Accept either winding; the mesh builder wants counter-clockwise.
    double area2 = 0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const auto& a = poly[i];
      const auto& b = poly[(i + 1) % poly.size()];
      area2 += a.x() * b.y() - a.y() * b.x();
    }
    if (area2 < 0) std::reverse(poly.begin(), poly.end());
    if (!detail::isConvexCcw(poly)) r.fail("base_m", "outline must be a convex polygon with non-zero area");
    const double height = requirePositive(r, "height_m");
    const double wall = requirePositive(r, "wall_thickness_m");
    const double bottom = r.has("bottom_thickness_m") ? requirePositive(r, "bottom_thickness_m") : 0.0;
    if (bottom >= height)
      r.fail("bottom_thickness_m", "floor of " + num(bottom) + " m fills the height " + num(height));
    if (!detail::makeOpenPrism(poly, height, wall, bottom, m))
      r.fail("wall_thickness_m", "walls of " + num(wall) + " m are too thick for the outline");
  } else {
    r.fail("type", "unknown primitive type '" + type +
                       "' (known: box, cylinder, cone, sphere, open_box, open_prism)");
  }
  detail::transform(m, readPose(r));
  return m;
}

TriangleMesh readMesh(const YamlReader& r, const fs::path& scene_dir) {
  r.rejectUnknownKeys({"name", "file", "scale", "position", "rpy_deg", "quaternion"});
  const std::string rel = r.require<std::string>("file");
  const fs::path path = fs::path(rel).is_absolute() ? fs::path(rel) : scene_dir / rel;
  TriangleMesh m = detail::readMeshFile(path.lexically_normal().string(), r.file(), r.keyPath("file"));
  Vec3 scale = Vec3::Ones();
  if (r.has("scale")) {
    if (r.isSequence("scale")) {
      scale = r.requireVec3("scale");
    } else {
      scale = Vec3::Constant(r.require<double>("scale"));
    }
    if (!(scale.array() > 0).all()) r.fail("scale", "must be > 0, got " + vecText(scale));
  }
  const Eigen::Vector3f sf = scale.cast<float>();
  for (auto& v : m.vertices_W) v = v.cwiseProduct(sf);
  detail::transform(m, readPose(r));
  return m;
}

std::string resolveRobotFile(const YamlReader& r, const fs::path& scene_dir) {
  const std::string rel = r.get<std::string>("file", "robots/ur10e.yaml");
  const fs::path p(rel);
  if (p.is_absolute()) {
    if (!pathExists(p)) r.fail("file", "robot description not found: '" + rel + "'");
    return p.lexically_normal().string();
  }
  // Relative to the scene file first (a scene shipped with its own robot), then the data dir.
  for (const fs::path& cand : {scene_dir / p, fs::path(dataDir()) / p})
    if (pathExists(cand)) return fs::absolute(cand).lexically_normal().string();
  r.fail("file", "robot description '" + rel + "' not found next to the scene (" + scene_dir.string() +
                     ") nor in the data directory (" + dataDir() + ")");
}

fs::path resolveSceneFile(const std::string& name_or_file) {
  const fs::path p(name_or_file);
  const bool looks_like_path = p.has_extension() || p.has_parent_path();
  if (looks_like_path) {
    if (!pathExists(p)) throw InputError(name_or_file, "", "scene file not found");
    return fs::absolute(p).lexically_normal();
  }
  const fs::path builtin = fs::path(dataDir()) / "scenes" / (name_or_file + ".yaml");
  if (!pathExists(builtin)) {
    std::string known;
    for (const auto& n : builtinSceneNames()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("", "scene", "no built-in scene or file named '" + name_or_file + "' (built-in: " + known + ")");
  }
  return fs::absolute(builtin).lexically_normal();
}

}  // namespace

std::size_t Scene::triangleCount() const {
  std::size_t n = 0;
  for (const auto& m : meshes) n += m.triangles.size();
  return n;
}

Scene loadScene(const std::string& name_or_file) {
  const fs::path file = resolveSceneFile(name_or_file);
  const fs::path dir = file.parent_path();
  const YamlReader r = YamlReader::fromFile(file.string());
  r.rejectUnknownKeys({"name", "description", "robot", "exploration_volume", "meshes", "primitives"});

  Scene s;
  s.file = file.string();
  s.name = r.get<std::string>("name", file.stem().string());

  const YamlReader ev = r.child("exploration_volume");
  ev.rejectUnknownKeys({"min", "max"});
  s.exploration_volume.min = ev.requireVec3("min");
  s.exploration_volume.max = ev.requireVec3("max");
  if (!(s.exploration_volume.max.array() > s.exploration_volume.min.array()).all())
    ev.fail("max", "must exceed min on every axis (zero or negative size): min " +
                       vecText(s.exploration_volume.min) + ", max " + vecText(s.exploration_volume.max));

  const YamlReader rob = r.child("robot");
  rob.rejectUnknownKeys({"file", "position", "rpy_deg", "quaternion", "start_joints"});
  s.robot.robot_file = resolveRobotFile(rob, dir);
  s.robot.T_W_B = readPose(rob);
  s.robot.start_joints = rob.requireDoubles("start_joints");
  if (s.robot.start_joints.empty()) rob.fail("start_joints", "must list one angle per joint, got none");

  const auto meshes = r.sequence("meshes");
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    TriangleMesh m = readMesh(meshes[i], dir);
    m.name = meshes[i].get<std::string>("name", meshes[i].path());
    s.meshes.push_back(std::move(m));
  }
  const auto prims = r.sequence("primitives");
  for (std::size_t i = 0; i < prims.size(); ++i) {
    TriangleMesh m = readPrimitive(prims[i]);
    m.name = prims[i].get<std::string>("name", prims[i].path());
    s.meshes.push_back(std::move(m));
  }
  if (s.triangleCount() == 0) r.fail("primitives", "the scene has no geometry (no meshes, no primitives)");
  return s;
}

void checkStartJoints(const Scene& scene, int dof) {
  if (static_cast<int>(scene.robot.start_joints.size()) != dof) {
    std::string list;
    for (double q : scene.robot.start_joints) list += (list.empty() ? "" : ", ") + num(q);
    throw InputError(scene.file, "robot.start_joints",
                     "expected " + std::to_string(dof) + " joint angles for '" + scene.robot.robot_file +
                         "', got " + std::to_string(scene.robot.start_joints.size()) + ": [" + list + "]");
  }
}

std::vector<std::string> builtinSceneNames() {
  std::vector<std::string> names;
  const fs::path dir = fs::path(dataDir()) / "scenes";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace nbv::scene
