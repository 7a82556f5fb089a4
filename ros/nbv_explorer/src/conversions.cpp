#include "conversions.hpp"

#include <sensor_msgs/point_cloud2_iterator.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <cmath>
#include <fstream>

#include "nbv/sensor/depth_image.hpp"
#include "nbv/core/error.hpp"
#include "nbv/map/octomap_binary.hpp"

namespace nbv::ros_node {

geometry_msgs::Pose toPose(const Isometry3& T) {
  geometry_msgs::Pose p;
  p.position.x = T.translation().x();
  p.position.y = T.translation().y();
  p.position.z = T.translation().z();
  const Eigen::Quaterniond q(T.rotation());
  p.orientation.x = q.x();
  p.orientation.y = q.y();
  p.orientation.z = q.z();
  p.orientation.w = q.w();
  return p;
}

Isometry3 toIsometry(const geometry_msgs::Pose& p) {
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(p.position.x, p.position.y, p.position.z);
  T.linear() = Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z)
                   .normalized()
                   .toRotationMatrix();
  return T;
}

namespace {

const sensor_msgs::PointField* field(const sensor_msgs::PointCloud2& msg, const std::string& name) {
  for (const auto& f : msg.fields)
    if (f.name == name) return &f;
  return nullptr;
}

template <typename T>
void appendPoints(const sensor_msgs::PointCloud2& msg, const Isometry3& T_W_P, PointCloud& out,
                  std::size_t& non_finite) {
  sensor_msgs::PointCloud2ConstIterator<T> x(msg, "x"), y(msg, "y"), z(msg, "z");
  const std::size_t n = std::size_t(msg.width) * msg.height;
  out.points_W.reserve(n);
  for (std::size_t i = 0; i < n; ++i, ++x, ++y, ++z) {
    const Vec3 p(*x, *y, *z);
    if (!p.allFinite()) {
      ++non_finite;
      continue;
    }
    out.points_W.push_back((T_W_P * p).cast<float>());
  }
}

}  // namespace

PointCloud toWorldCloud(const sensor_msgs::PointCloud2& msg, const Isometry3& T_W_P, const Vec3& origin_W,
                        std::size_t* non_finite) {
  const sensor_msgs::PointField* fx = field(msg, "x");
  if (!fx || !field(msg, "y") || !field(msg, "z"))
    throw InputError("PointCloud2 from frame '" + msg.header.frame_id + "' has no x, y and z fields");
  for (const char* name : {"x", "y", "z"})
    if (field(msg, name)->datatype != fx->datatype)
      throw InputError("PointCloud2 from frame '" + msg.header.frame_id + "': x, y and z differ in type");
  if (std::size_t(msg.row_step) * msg.height > msg.data.size() || std::size_t(msg.point_step) * msg.width > msg.row_step)
    throw InputError("PointCloud2 from frame '" + msg.header.frame_id + "': data shorter than width x height points");
  PointCloud out;
  out.origin_W = origin_W;
  std::size_t bad = 0;
  if (fx->datatype == sensor_msgs::PointField::FLOAT32) {
    appendPoints<float>(msg, T_W_P, out, bad);
  } else if (fx->datatype == sensor_msgs::PointField::FLOAT64) {
    appendPoints<double>(msg, T_W_P, out, bad);
  } else {
    throw InputError("PointCloud2 from frame '" + msg.header.frame_id + "': x, y, z must be FLOAT32 or FLOAT64");
  }
  if (non_finite) *non_finite = bad;
  return out;
}

PointCloud depthImageToWorldCloud(const sensor_msgs::Image& image, const sensor_msgs::CameraInfo& info,
                                  const Isometry3& T_W_O, double no_return_depth_m, std::size_t* no_return) {
  sensor::DepthImageView view{image.header.frame_id, image.encoding, image.width, image.height, image.step,
                                  image.is_bigendian != 0, image.data.data(), image.data.size()};
  sensor::CameraInfoView calibration{info.width, info.height, info.binning_x, info.binning_y, info.roi.width,
                                         info.roi.height, {}};
  std::copy(info.K.begin(), info.K.end(), calibration.K.begin());
  return sensor::depthImageToWorldCloud(view, calibration, T_W_O, no_return_depth_m, no_return);
}

trajectory::JointLimits scaledLimits(const std::vector<std::string>& joint_names, const VectorX& velocity_limits,
                                     const VectorX& acceleration_limits, double velocity_scale,
                                     double acceleration_scale, const std::string& robot_file) {
  if (!(velocity_scale > 0 && velocity_scale <= 1))
    throw InputError("~velocity_scale", "", "must be in (0, 1], got " + std::to_string(velocity_scale));
  if (!(acceleration_scale > 0 && acceleration_scale <= 1))
    throw InputError("~acceleration_scale", "", "must be in (0, 1], got " + std::to_string(acceleration_scale));
  const auto dof = static_cast<Eigen::Index>(joint_names.size());
  if (velocity_limits.size() != dof || acceleration_limits.size() != dof)
    throw std::logic_error("scaledLimits: one velocity and one acceleration limit per joint");
  for (Eigen::Index j = 0; j < dof; ++j)
    if (!std::isfinite(acceleration_limits(j)))
      throw InputError(robot_file, "joint_limits." + joint_names[static_cast<std::size_t>(j)] + ".acceleration",
                       "missing: a URDF has no acceleration limits, and trajectories need one per joint");
  return {velocity_scale * velocity_limits, acceleration_scale * acceleration_limits};
}

trajectory_msgs::JointTrajectory toJointTrajectory(const trajectory::Trajectory& traj,
                                                   const std::vector<std::string>& joint_names, bool with_start) {
  trajectory_msgs::JointTrajectory msg;
  msg.joint_names = joint_names;
  for (std::size_t i = with_start ? 0 : 1; i < traj.points.size(); ++i) {
    const trajectory::TrajectoryPoint& p = traj.points[i];
    trajectory_msgs::JointTrajectoryPoint out;
    out.positions.assign(p.q.data(), p.q.data() + p.q.size());
    out.velocities.assign(p.qd.data(), p.qd.data() + p.qd.size());
    out.accelerations.assign(p.qdd.data(), p.qdd.data() + p.qdd.size());
    out.time_from_start = ros::Duration(p.t);
    msg.points.push_back(std::move(out));
  }
  return msg;
}

namespace {

YAML::Node parseMap(const std::string& text, const std::string& what) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(what, "", std::string("not valid YAML: ") + e.what());
  }
  if (n.IsNull()) return YAML::Node(YAML::NodeType::Map);
  if (!n.IsMap()) throw InputError(what, "", "must be a YAML map of config sections");
  return n;
}

void mergeInto(YAML::Node base, const YAML::Node& over) {
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>();
    YAML::Node b = base[key];
    if (b.IsMap() && kv.second.IsMap()) {
      mergeInto(b, kv.second);
    } else {
      base[key] = YAML::Clone(kv.second);
    }
  }
}

YAML::Node fromXmlRpc(const XmlRpc::XmlRpcValue& v) {
  XmlRpc::XmlRpcValue& m = const_cast<XmlRpc::XmlRpcValue&>(v);  // XmlRpc's accessors are not const
  switch (m.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return YAML::Node(static_cast<bool>(m));
    case XmlRpc::XmlRpcValue::TypeInt: return YAML::Node(static_cast<int>(m));
    case XmlRpc::XmlRpcValue::TypeDouble: return YAML::Node(static_cast<double>(m));
    case XmlRpc::XmlRpcValue::TypeString: return YAML::Node(static_cast<std::string>(m));
    case XmlRpc::XmlRpcValue::TypeArray: {
      YAML::Node seq(YAML::NodeType::Sequence);
      for (int i = 0; i < m.size(); ++i) seq.push_back(fromXmlRpc(m[i]));
      return seq;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      YAML::Node map(YAML::NodeType::Map);
      for (auto it = m.begin(); it != m.end(); ++it) map[it->first] = fromXmlRpc(it->second);
      return map;
    }
    default: return YAML::Node();
  }
}

}  // namespace

std::string mergeYaml(const std::string& base, const std::string& overrides, const std::string& what) {
  YAML::Node b = parseMap(base, what);
  mergeInto(b, parseMap(overrides, what + " (overrides)"));
  YAML::Emitter out;
  out << b;
  return out.c_str();
}

std::string toYaml(const XmlRpc::XmlRpcValue& value) {
  YAML::Emitter out;
  out << fromXmlRpc(value);
  return out.c_str();
}

octomap_msgs::Octomap toOctomapMsg(const map::OccupancyMap& map, const std::string& frame_id) {
  map::OctomapBinary tree = map::octomapBinary(map);
  octomap_msgs::Octomap msg;
  msg.header.frame_id = frame_id;
  msg.header.stamp = ros::Time::now();
  msg.binary = true;
  msg.id = tree.id;
  msg.resolution = tree.resolution;
  msg.data.assign(tree.data.begin(), tree.data.end());
  return msg;
}

namespace {

std_msgs::ColorRGBA rgba(float r, float g, float b, float a) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

geometry_msgs::Point point(const Vec3& p) {
  geometry_msgs::Point q;
  q.x = p.x();
  q.y = p.y();
  q.z = p.z();
  return q;
}

visualization_msgs::Marker marker(const std::string& ns, int type, const std::string& frame_id) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame_id;
  m.header.stamp = ros::Time::now();
  m.ns = ns;
  m.id = 0;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1;
  m.scale.x = m.scale.y = m.scale.z = 1;
  m.color = rgba(1, 1, 1, 1);
  return m;
}

/// Blue (low) to red (high) for t in [0, 1].
std_msgs::ColorRGBA heat(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return rgba(static_cast<float>(t), 0.2f, static_cast<float>(1 - t), 1);
}

}  // namespace

visualization_msgs::MarkerArray iterationMarkers(const map::OccupancyMap& map,
                                                 const exploration::IterationRecord* record,
                                                 const sensor::CameraIntrinsics& camera, const std::string& frame_id,
                                                 bool free_and_unknown) {
  visualization_msgs::MarkerArray out;
  const map::VoxelGrid& grid = map.explorationGrid();
  const std::vector<map::VoxelState>& states = map.explorationStates();
  const double res = map.resolution();
  struct Layer {
    const char* ns;
    map::VoxelState state;
    std_msgs::ColorRGBA color;
    double scale;
  };
  std::vector<Layer> layers{{"occupied", map::VoxelState::Occupied, rgba(0.9f, 0.5f, 0.1f, 1.0f), 1.0}};
  if (free_and_unknown) {
    layers.push_back({"free", map::VoxelState::Free, rgba(0.2f, 0.8f, 0.2f, 0.08f), 0.5});
    layers.push_back({"unknown", map::VoxelState::Unknown, rgba(0.5f, 0.5f, 0.5f, 0.25f), 0.3});
  }
  for (const Layer& l : layers) {
    visualization_msgs::Marker m = marker(l.ns, visualization_msgs::Marker::CUBE_LIST, frame_id);
    m.scale.x = m.scale.y = m.scale.z = res * l.scale;
    m.color = l.color;
    for (std::size_t i = 0; i < states.size(); ++i)
      if (states[i] == l.state) m.points.push_back(point(grid.center(grid.fromLinear(i))));
    if (m.points.empty()) m.action = visualization_msgs::Marker::DELETE;
    out.markers.push_back(std::move(m));
  }
  if (!record) return out;

  visualization_msgs::Marker centroids = marker("clusters", visualization_msgs::Marker::SPHERE_LIST, frame_id);
  centroids.scale.x = centroids.scale.y = centroids.scale.z = 2 * res;
  centroids.color = rgba(0.8f, 0.1f, 0.8f, 1);
  for (const auto& c : record->clusters) centroids.points.push_back(point(c.centroid_W));
  if (centroids.points.empty()) centroids.action = visualization_msgs::Marker::DELETE;
  out.markers.push_back(centroids);

  // Candidates: one arrow per view along its optical axis, coloured by score relative to the best.
  visualization_msgs::Marker clear = marker("candidates", visualization_msgs::Marker::ARROW, frame_id);
  clear.action = visualization_msgs::Marker::DELETEALL;
  out.markers.insert(out.markers.begin(), clear);
  double best = 0;
  for (const auto& c : record->candidates) best = std::max(best, c.score);
  for (std::size_t k = 0; k < record->candidates.size(); ++k) {
    const auto& c = record->candidates[k];
    visualization_msgs::Marker a = marker("candidates", visualization_msgs::Marker::ARROW, frame_id);
    a.id = static_cast<int>(k);
    const Vec3 o = c.candidate.T_W_C.translation();
    const Vec3 z = c.candidate.T_W_C.linear().col(2);
    a.points = {point(o), point(o + 0.12 * z)};
    a.scale.x = 0.01;
    a.scale.y = 0.02;
    a.scale.z = 0.02;
    a.color = heat(best > 0 ? c.score / best : 0);
    out.markers.push_back(a);
  }

  visualization_msgs::Marker chosen = marker("chosen", visualization_msgs::Marker::ARROW, frame_id);
  visualization_msgs::Marker frustum = marker("frustum", visualization_msgs::Marker::LINE_LIST, frame_id);
  if (record->chosen && *record->chosen < record->candidates.size()) {
    const Isometry3& T = record->candidates[*record->chosen].candidate.T_W_C;
    const Vec3 o = T.translation();
    chosen.points = {point(o), point(o + 0.25 * T.linear().col(2))};
    chosen.scale.x = 0.02;
    chosen.scale.y = 0.04;
    chosen.scale.z = 0.05;
    chosen.color = rgba(0.1f, 1.0f, 0.1f, 1);
    // The frustum to the sensor's far range: apex at the optical centre, the image corners' rays.
    frustum.scale.x = 0.005;
    frustum.color = rgba(0.1f, 1.0f, 0.1f, 0.8f);
    const double w = camera.width, h = camera.height;
    const Vec3 corners[4] = {camera.pixelRay(0, 0), camera.pixelRay(w, 0), camera.pixelRay(w, h), camera.pixelRay(0, h)};
    Vec3 far[4];
    for (int i = 0; i < 4; ++i) far[i] = T * (corners[i] / corners[i].z() * camera.max_range_m);
    for (int i = 0; i < 4; ++i) {
      frustum.points.push_back(point(o));
      frustum.points.push_back(point(far[i]));
      frustum.points.push_back(point(far[i]));
      frustum.points.push_back(point(far[(i + 1) % 4]));
    }
  } else {
    chosen.action = frustum.action = visualization_msgs::Marker::DELETE;
  }
  out.markers.push_back(chosen);
  out.markers.push_back(frustum);
  return out;
}

nav_msgs::Path cameraPath(const std::vector<Isometry3>& poses, const std::string& frame_id) {
  nav_msgs::Path path;
  path.header.frame_id = frame_id;
  path.header.stamp = ros::Time::now();
  for (const Isometry3& T : poses) {
    geometry_msgs::PoseStamped p;
    p.header = path.header;
    p.pose = toPose(T);
    path.poses.push_back(p);
  }
  return path;
}

}  // namespace nbv::ros_node
