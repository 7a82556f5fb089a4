#include "urdf_chain.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "nbv/core/error.hpp"
#include "mesh_cover.hpp"
#include "nbv/core/path_checks.hpp"

namespace nbv::robot::detail {

namespace {

KDL::Vector toKdl(const urdf::Vector3& v) { return KDL::Vector(v.x, v.y, v.z); }

KDL::Frame toKdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    toKdl(p.position));
}

Isometry3 toEigen(const urdf::Pose& p) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Quat(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  T.translation() = Vec3(p.position.x, p.position.y, p.position.z);
  return T;
}

/// kdl_parser's toKdl(JointSharedPtr): the joint axis and origin are expressed in the parent
/// link frame, so the KDL joint sits at F_parent_joint.p with axis F_parent_joint.M * axis.
KDL::Joint toKdlJoint(const urdf::Joint& j, const std::string& file) {
  const KDL::Frame F_parent_joint = toKdl(j.parent_to_joint_origin_transform);
  switch (j.type) {
    case urdf::Joint::FIXED:
      return KDL::Joint(j.name, KDL::Joint::None);
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return KDL::Joint(j.name, F_parent_joint.p, F_parent_joint.M * toKdl(j.axis), KDL::Joint::RotAxis);
    case urdf::Joint::PRISMATIC:
      return KDL::Joint(j.name, F_parent_joint.p, F_parent_joint.M * toKdl(j.axis), KDL::Joint::TransAxis);
    default:
      throw InputError(file, "joint " + j.name,
                       "unsupported joint type in the chain (only revolute, continuous, prismatic, fixed)");
  }
}

/// A <mesh filename>: a path relative to the URDF, absolute, file://, or package://NAME/... found
/// in a directory of $ROS_PACKAGE_PATH or an ancestor of the URDF's directory named NAME.
std::string resolveMeshFile(const std::string& name, const std::string& urdf_file, const std::string& field) {
  namespace fs = std::filesystem;
  const fs::path urdf_dir = fs::absolute(urdf_file).parent_path();
  const std::string file_scheme = "file://", package_scheme = "package://";
  if (name.rfind(file_scheme, 0) == 0) return fs::path(name.substr(file_scheme.size())).lexically_normal().string();
  if (name.rfind(package_scheme, 0) != 0) {
    const fs::path p(name);
    return (p.is_absolute() ? p : urdf_dir / p).lexically_normal().string();
  }
  const std::string rest = name.substr(package_scheme.size());
  const std::size_t slash = rest.find('/');
  const std::string package = rest.substr(0, slash), inside = slash == std::string::npos ? "" : rest.substr(slash + 1);
  std::vector<fs::path> candidates;
  for (fs::path d = urdf_dir; !d.empty() && d != d.parent_path(); d = d.parent_path())
    if (d.filename() == package) candidates.push_back(d / inside);
  if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
    std::stringstream dirs(env);
    for (std::string d; std::getline(dirs, d, ':');)
      if (!d.empty()) candidates.push_back(fs::path(d) / package / inside);
  }
  for (const fs::path& c : candidates)
    if (isRegularFile(c)) return c.lexically_normal().string();
  throw InputError(urdf_file, field,
                   "mesh '" + name + "' not found: package '" + package +
                       "' is neither an ancestor directory of the URDF nor in $ROS_PACKAGE_PATH");
}

/// The mesh, placed in the link frame, and its capsule cover appended to `out`.
void appendMesh(const urdf::Link& link, const urdf::Collision& c, const std::string& file, const std::string& field,
                std::vector<CollisionShape>& out, std::vector<CollisionMesh>& meshes) {
  const auto& mesh = static_cast<const urdf::Mesh&>(*c.geometry);
  const Vec3 scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
  if (!(scale.array() > 0).all()) throw InputError(file, field, "mesh scale must be > 0");
  const std::string path = resolveMeshFile(mesh.filename, file, field);
  const CoveredMesh& covered = readCoveredMesh(path, scale, file, field);
  const Isometry3 T_L_M = toEigen(c.origin);
  CollisionMesh m;
  m.link = link.name;
  m.file = path;
  m.triangles = covered.triangles;
  m.vertices_L.reserve(covered.vertices.size());
  for (const Vec3& v : covered.vertices) m.vertices_L.push_back(T_L_M * v);
  for (CollisionShape s : covered.cover) {
    s.link = link.name;
    s.T_L_S = T_L_M * s.T_L_S;
    s.mesh = static_cast<int>(meshes.size());
    out.push_back(s);
  }
  meshes.push_back(std::move(m));
}

void appendShapes(const urdf::Link& link, const std::string& file, std::vector<CollisionShape>& out,
                  std::vector<CollisionMesh>& meshes) {
  for (const auto& c : link.collision_array) {
    if (!c || !c->geometry) continue;
    CollisionShape s;
    s.link = link.name;
    s.T_L_S = toEigen(c->origin);
    const std::string field = "link " + link.name + " collision";
    if (c->geometry->type == urdf::Geometry::MESH) {
      appendMesh(link, *c, file, field, out, meshes);
      continue;
    }
    switch (c->geometry->type) {
      case urdf::Geometry::SPHERE: {
        s.type = CollisionShape::Type::Sphere;
        s.radius_m = static_cast<const urdf::Sphere&>(*c->geometry).radius;
        if (!(s.radius_m > 0)) throw InputError(file, field, "sphere radius must be > 0");
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cyl = static_cast<const urdf::Cylinder&>(*c->geometry);
        s.type = CollisionShape::Type::Capsule;
        s.radius_m = cyl.radius;
        s.length_m = cyl.length;
        if (!(s.radius_m > 0) || !(s.length_m >= 0)) {
          throw InputError(file, field, "cylinder needs radius > 0 and length >= 0");
        }
        break;
      }
      case urdf::Geometry::BOX: {
        const auto& box = static_cast<const urdf::Box&>(*c->geometry);
        s.type = CollisionShape::Type::Box;
        s.size_m = Vec3(box.dim.x, box.dim.y, box.dim.z);
        if (!(s.size_m.array() > 0).all()) throw InputError(file, field, "box sizes must be > 0");
        break;
      }
      default:
        throw InputError(file, field, "unknown collision geometry (sphere, cylinder, box and mesh are read)");
    }
    out.push_back(s);
  }
}

}  // namespace

namespace {

urdf::ModelInterfaceSharedPtr parseUrdfFile(const std::string& urdf_file) {
  if (!isRegularFile(urdf_file)) throw InputError(urdf_file, "urdf", "file not found");
  std::ifstream in(urdf_file);
  std::stringstream text;
  text << in.rdbuf();
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text.str());
  if (!model) throw InputError(urdf_file, "urdf", "not a valid URDF (urdfdom could not parse it)");
  return model;
}

}  // namespace

Isometry3 fixedTransformBelow(const std::string& urdf_file, const std::string& parent_link,
                              const std::string& child_link, const std::string& field) {
  const urdf::ModelInterfaceSharedPtr model = parseUrdfFile(urdf_file);
  if (!model->getLink(parent_link)) throw InputError(urdf_file, field, "link '" + parent_link + "' not in the URDF");
  urdf::LinkConstSharedPtr l = model->getLink(child_link);
  if (!l) throw InputError(urdf_file, field, "link '" + child_link + "' not in the URDF");
  Isometry3 T_child_in_parent = Isometry3::Identity();
  while (l->name != parent_link) {
    const urdf::JointConstSharedPtr j = l->parent_joint;
    if (!j) throw InputError(urdf_file, field, "link '" + child_link + "' is not below '" + parent_link + "'");
    if (j->type != urdf::Joint::FIXED)
      throw InputError(urdf_file, field,
                       "joint '" + j->name + "' between '" + parent_link + "' and '" + child_link +
                           "' is not fixed: a camera mount must not move");
    T_child_in_parent = toEigen(j->parent_to_joint_origin_transform) * T_child_in_parent;
    l = l->getParent();
  }
  return T_child_in_parent;
}

UrdfChain parseUrdfChain(const std::string& urdf_file, const std::string& base_link,
                         const std::string& tip_link) {
  const urdf::ModelInterfaceSharedPtr model = parseUrdfFile(urdf_file);

  const urdf::LinkConstSharedPtr base = model->getLink(base_link);
  if (!base) throw InputError(urdf_file, "base_link", "link '" + base_link + "' not in the URDF");
  const urdf::LinkConstSharedPtr tip = model->getLink(tip_link);
  if (!tip) throw InputError(urdf_file, "tip_link", "link '" + tip_link + "' not in the URDF");

  // Walk from the tip up to the base: a link has one parent joint, so this is the unique path.
  std::vector<urdf::LinkConstSharedPtr> links;  // tip .. (excluding base)
  for (urdf::LinkConstSharedPtr l = tip; l->name != base_link;) {
    links.push_back(l);
    l = l->getParent();
    if (!l) {
      throw InputError(urdf_file, "tip_link",
                       "links '" + base_link + "' and '" + tip_link + "' do not form a chain ('" + tip_link +
                           "' is not below '" + base_link + "')");
    }
  }
  std::reverse(links.begin(), links.end());

  UrdfChain out;
  appendShapes(*base, urdf_file, out.shapes, out.meshes);
  std::vector<double> lo, hi, vel;
  for (const auto& l : links) {
    const urdf::Joint& j = *l->parent_joint;
    const KDL::Joint kj = toKdlJoint(j, urdf_file);
    out.chain.addSegment(KDL::Segment(l->name, kj, toKdl(j.parent_to_joint_origin_transform)));
    if (j.type != urdf::Joint::FIXED) {
      out.joint_names.push_back(j.name);
      const bool rev = j.type != urdf::Joint::PRISMATIC;
      out.revolute.push_back(rev);
      vel.push_back(j.limits && j.limits->velocity > 0 ? j.limits->velocity
                                                       : std::numeric_limits<double>::infinity());
      if (j.type == urdf::Joint::CONTINUOUS) {
        // Unbounded joints get two turns, like the UR's +-2*pi, so paths need no wrap-around.
        lo.push_back(-2 * M_PI);
        hi.push_back(2 * M_PI);
      } else {
        if (!j.limits) throw InputError(urdf_file, "joint " + j.name + " limit", "missing <limit>");
        if (!(j.limits->lower < j.limits->upper)) {
          throw InputError(urdf_file, "joint " + j.name + " limit",
                           "lower (" + std::to_string(j.limits->lower) + ") must be < upper (" +
                               std::to_string(j.limits->upper) + ")");
        }
        lo.push_back(j.limits->lower);
        hi.push_back(j.limits->upper);
      }
    }
    appendShapes(*l, urdf_file, out.shapes, out.meshes);
  }
  if (out.joint_names.empty()) {
    throw InputError(urdf_file, "tip_link", "no movable joint between '" + base_link + "' and '" + tip_link + "'");
  }
  out.lower = Eigen::Map<VectorX>(lo.data(), static_cast<Eigen::Index>(lo.size()));
  out.upper = Eigen::Map<VectorX>(hi.data(), static_cast<Eigen::Index>(hi.size()));
  out.max_velocity = Eigen::Map<VectorX>(vel.data(), static_cast<Eigen::Index>(vel.size()));
  return out;
}

}  // namespace nbv::robot::detail
