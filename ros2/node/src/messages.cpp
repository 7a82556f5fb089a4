#include "nbv/ros2/messages.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "nbv/core/error.hpp"
#include "nbv/map/octomap_binary.hpp"

namespace nbv::ros2 {

double now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

builtin_interfaces_msg_dds__Time_ toStamp(double s) {
  const double whole = std::floor(s);
  builtin_interfaces_msg_dds__Time_ t;
  t.sec_ = static_cast<std::int32_t>(whole);
  t.nanosec_ = static_cast<std::uint32_t>(std::min(999999999.0, std::round((s - whole) * 1e9)));
  return t;
}

double seconds(const builtin_interfaces_msg_dds__Time_& t) { return t.sec_ + 1e-9 * t.nanosec_; }

char* SampleStorage::text(const std::string& s) { return texts_.emplace_back(s).data(); }

namespace {

std::string str(const char* s) { return s ? std::string(s) : std::string(); }

void header(std_msgs_msg_dds__Header_& h, SampleStorage& storage, const std::string& frame_id, double stamp) {
  h.stamp_ = toStamp(stamp);
  h.frame_id_ = storage.text(frame_id);
}

std::vector<double> values(const VectorX& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

geometry_msgs_msg_dds__Transform_ toTransform(const Isometry3& T) {
  geometry_msgs_msg_dds__Transform_ t;
  const Eigen::Quaterniond r(T.rotation());
  t.translation_ = {T.translation().x(), T.translation().y(), T.translation().z()};
  t.rotation_ = {r.x(), r.y(), r.z(), r.w()};
  return t;
}

Isometry3 toIsometry(const geometry_msgs_msg_dds__Transform_& t) {
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(t.translation_.x_, t.translation_.y_, t.translation_.z_);
  T.linear() = Eigen::Quaterniond(t.rotation_.w_, t.rotation_.x_, t.rotation_.y_, t.rotation_.z_).normalized()
                   .toRotationMatrix();
  return T;
}

}  // namespace

CloudFrame toCloudFrame(const sensor_msgs_msg_dds__PointCloud2_& msg) {
  CloudFrame c;
  c.stamp = seconds(msg.header_.stamp_);
  c.frame_id = str(msg.header_.frame_id_);
  c.width = msg.width_;
  c.height = msg.height_;
  c.point_step = msg.point_step_;
  c.row_step = msg.row_step_;
  c.big_endian = msg.is_bigendian_;
  for (std::uint32_t i = 0; i < msg.fields_._length; ++i) {
    const auto& f = msg.fields_._buffer[i];
    c.fields.push_back({str(f.name_), f.offset_, f.datatype_});
  }
  c.data.assign(msg.data_._buffer, msg.data_._buffer + msg.data_._length);
  return c;
}

PointCloud toWorldCloud(const CloudFrame& cloud, const Isometry3& T_W_P, const Vec3& origin_W, std::size_t* non_finite) {
  // sensor_msgs/PointField datatypes (PointField.msg): FLOAT32 = 7, FLOAT64 = 8.
  constexpr std::uint8_t kFloat32 = 7, kFloat64 = 8;
  const std::string where = "PointCloud2 in frame '" + cloud.frame_id + "'";
  const CloudFrame::Field* xyz[3] = {nullptr, nullptr, nullptr};
  for (const auto& f : cloud.fields)
    for (int k = 0; k < 3; ++k)
      if (f.name == std::string(1, char('x' + k))) xyz[k] = &f;
  for (int k = 0; k < 3; ++k) {
    if (!xyz[k]) throw InputError(where, "fields", "no " + std::string(1, char('x' + k)) + " field");
    if (xyz[k]->datatype != kFloat32 && xyz[k]->datatype != kFloat64)
      throw InputError(where, "fields", "x, y and z must be FLOAT32 or FLOAT64");
    if (xyz[k]->offset + (xyz[k]->datatype == kFloat32 ? 4u : 8u) > cloud.point_step)
      throw InputError(where, "point_step", "a field lies beyond the point step");
  }
  if (cloud.big_endian) throw InputError(where, "is_bigendian", "big-endian clouds are not supported");
  if (std::size_t(cloud.row_step) * cloud.height > cloud.data.size() ||
      std::size_t(cloud.point_step) * cloud.width > cloud.row_step)
    throw InputError(where, "data", "shorter than row_step x height");
  auto read = [&](const std::uint8_t* p, const CloudFrame::Field& f) {
    if (f.datatype == kFloat32) {
      float v;
      std::memcpy(&v, p + f.offset, 4);
      return double(v);
    }
    double v;
    std::memcpy(&v, p + f.offset, 8);
    return v;
  };
  PointCloud out;
  out.origin_W = origin_W;
  out.points_W.reserve(std::size_t(cloud.width) * cloud.height);
  std::size_t skipped = 0;
  for (std::uint32_t row = 0; row < cloud.height; ++row)
    for (std::uint32_t col = 0; col < cloud.width; ++col) {
      const std::uint8_t* p = cloud.data.data() + std::size_t(row) * cloud.row_step + std::size_t(col) * cloud.point_step;
      const Vec3 v(read(p, *xyz[0]), read(p, *xyz[1]), read(p, *xyz[2]));
      if (!v.allFinite()) {
        ++skipped;
        continue;
      }
      out.points_W.push_back((T_W_P * v).cast<float>());
    }
  if (non_finite) *non_finite = skipped;
  return out;
}

std::unique_ptr<DepthFrame> toDepthFrame(const sensor_msgs_msg_dds__Image_& msg) {
  auto f = std::make_unique<DepthFrame>();
  f->stamp = seconds(msg.header_.stamp_);
  f->data.assign(msg.data_._buffer, msg.data_._buffer + msg.data_._length);
  f->view = {str(msg.header_.frame_id_), str(msg.encoding_), msg.width_, msg.height_, msg.step_,
             msg.is_bigendian_ != 0, f->data.data(), f->data.size()};
  return f;
}

sensor::CameraInfoView toCameraInfo(const sensor_msgs_msg_dds__CameraInfo_& msg) {
  sensor::CameraInfoView info{msg.width_, msg.height_, msg.binning_x_, msg.binning_y_, msg.roi_.width_,
                                  msg.roi_.height_, {}};
  std::copy(std::begin(msg.k_), std::end(msg.k_), info.K.begin());
  return info;
}

std::unique_ptr<Outgoing<sensor_msgs_msg_dds__Image_>> imageMessage(const std::string& encoding, std::uint32_t width,
                                                                    std::uint32_t height, std::uint32_t step,
                                                                    bool big_endian, std::vector<std::uint8_t> data,
                                                                    const std::string& frame_id, double stamp) {
  auto out = std::make_unique<Outgoing<sensor_msgs_msg_dds__Image_>>();
  auto& m = out->msg;
  header(m.header_, out->storage, frame_id, stamp);
  m.width_ = width;
  m.height_ = height;
  m.step_ = step;
  m.encoding_ = out->storage.text(encoding);
  m.is_bigendian_ = big_endian;
  fill(m.data_, out->storage, std::move(data));
  return out;
}

std::unique_ptr<Outgoing<sensor_msgs_msg_dds__CameraInfo_>> cameraInfoMessage(std::uint32_t width, std::uint32_t height,
                                                                              const std::array<double, 9>& K,
                                                                              const std::array<double, 12>& P,
                                                                              const std::string& frame_id, double stamp) {
  auto out = std::make_unique<Outgoing<sensor_msgs_msg_dds__CameraInfo_>>();
  auto& m = out->msg;
  header(m.header_, out->storage, frame_id, stamp);
  m.width_ = width;
  m.height_ = height;
  m.distortion_model_ = out->storage.text("plumb_bob");
  fill(m.d_, out->storage, std::vector<double>(5, 0.0));
  std::copy(K.begin(), K.end(), m.k_);
  const double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::copy(std::begin(R), std::end(R), m.r_);
  std::copy(P.begin(), P.end(), m.p_);
  return out;
}

std::unique_ptr<Outgoing<sensor_msgs_msg_dds__PointCloud2_>> cloudMessage(const std::vector<Vec3f>& points_P,
                                                                          const std::string& frame_id, double stamp) {
  auto out = std::make_unique<Outgoing<sensor_msgs_msg_dds__PointCloud2_>>();
  auto& m = out->msg;
  header(m.header_, out->storage, frame_id, stamp);
  m.height_ = 1;
  m.width_ = static_cast<std::uint32_t>(points_P.size());
  std::vector<sensor_msgs_msg_dds__PointField_> fields;
  for (std::uint32_t k = 0; k < 3; ++k)
    fields.push_back({out->storage.text(std::string(1, char('x' + k))), 4 * k, 7, 1});
  fill(m.fields_, out->storage, std::move(fields));
  m.is_bigendian_ = false;
  m.point_step_ = 12;
  m.row_step_ = 12 * m.width_;
  std::vector<std::uint8_t> data(12 * points_P.size());
  for (std::size_t i = 0; i < points_P.size(); ++i) std::memcpy(data.data() + 12 * i, points_P[i].data(), 12);
  fill(m.data_, out->storage, std::move(data));
  m.is_dense_ = true;
  return out;
}

std::unique_ptr<Outgoing<sensor_msgs_msg_dds__JointState_>> jointStateMessage(const std::vector<std::string>& names,
                                                                              const VectorX& q, const VectorX& qd,
                                                                              double stamp) {
  auto out = std::make_unique<Outgoing<sensor_msgs_msg_dds__JointState_>>();
  header(out->msg.header_, out->storage, "", stamp);
  fillStrings(out->msg.name_, out->storage, names);
  fill(out->msg.position_, out->storage, values(q));
  fill(out->msg.velocity_, out->storage, values(qd));
  fill(out->msg.effort_, out->storage, std::vector<double>{});
  return out;
}

std::unique_ptr<Outgoing<tf2_msgs_msg_dds__TFMessage_>> tfMessage(const std::vector<StampedTransform>& transforms) {
  auto out = std::make_unique<Outgoing<tf2_msgs_msg_dds__TFMessage_>>();
  std::vector<geometry_msgs_msg_dds__TransformStamped_> list;
  for (const StampedTransform& t : transforms) {
    geometry_msgs_msg_dds__TransformStamped_ ts{};
    header(ts.header_, out->storage, t.parent, t.stamp);
    ts.child_frame_id_ = out->storage.text(t.child);
    ts.transform_ = toTransform(t.T_parent_child);
    list.push_back(ts);
  }
  fill(out->msg.transforms_, out->storage, std::move(list));
  return out;
}

std::vector<StampedTransform> fromTfMessage(const tf2_msgs_msg_dds__TFMessage_& msg) {
  std::vector<StampedTransform> out;
  for (std::uint32_t i = 0; i < msg.transforms_._length; ++i) {
    const auto& t = msg.transforms_._buffer[i];
    out.push_back({str(t.header_.frame_id_), str(t.child_frame_id_), seconds(t.header_.stamp_), toIsometry(t.transform_)});
  }
  return out;
}

geometry_msgs_msg_dds__Pose_ toPose(const Isometry3& T) {
  const geometry_msgs_msg_dds__Transform_ t = toTransform(T);
  return {{t.translation_.x_, t.translation_.y_, t.translation_.z_}, t.rotation_};
}

std::unique_ptr<Outgoing<trajectory_msgs_msg_dds__JointTrajectory_>> jointTrajectoryMessage(
    const trajectory::Trajectory& traj, const std::vector<std::string>& joint_names) {
  auto out = std::make_unique<Outgoing<trajectory_msgs_msg_dds__JointTrajectory_>>();
  fillJointTrajectory(out->msg, out->storage, traj, joint_names);
  return out;
}

void fillJointTrajectory(trajectory_msgs_msg_dds__JointTrajectory_& msg, SampleStorage& storage,
                         const trajectory::Trajectory& traj, const std::vector<std::string>& joint_names,
                         bool with_start) {
  header(msg.header_, storage, "", 0.0);
  fillStrings(msg.joint_names_, storage, joint_names);
  std::vector<trajectory_msgs_msg_dds__JointTrajectoryPoint_> points;
  for (std::size_t i = with_start ? 0 : 1; i < traj.points.size(); ++i) {
    const trajectory::TrajectoryPoint& p = traj.points[i];
    trajectory_msgs_msg_dds__JointTrajectoryPoint_ pt{};
    fill(pt.positions_, storage, values(p.q));
    fill(pt.velocities_, storage, values(p.qd));
    fill(pt.accelerations_, storage, values(p.qdd));
    fill(pt.effort_, storage, std::vector<double>{});
    const builtin_interfaces_msg_dds__Time_ t = toStamp(p.t);
    pt.time_from_start_ = {t.sec_, t.nanosec_};
    points.push_back(pt);
  }
  fill(msg.points_, storage, std::move(points));
}

std::unique_ptr<Outgoing<octomap_msgs_msg_dds__Octomap_>> octomapMessage(const map::OccupancyMap& map,
                                                                        const std::string& frame_id, double stamp) {
  map::OctomapBinary tree = map::octomapBinary(map);
  auto out = std::make_unique<Outgoing<octomap_msgs_msg_dds__Octomap_>>();
  header(out->msg.header_, out->storage, frame_id, stamp);
  out->msg.binary_ = true;
  out->msg.id_ = out->storage.text(tree.id);
  out->msg.resolution_ = tree.resolution;
  fill(out->msg.data_, out->storage, std::move(tree.data));
  return out;
}

}  // namespace nbv::ros2
