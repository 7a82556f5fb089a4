// The ROS 2 messages the node and the simulator exchange, as Cyclone's generated C samples, and
// their conversions to the engine's types. Outgoing samples point into storage that an Outgoing<T>
// owns (Cyclone's C sequences do not own their buffers when _release is false), so a sample lives
// exactly as long as the object that built it. Incoming samples are read while Cyclone lends them
// (Subscriptions) and converted at once into owned C++ values.
#pragma once

#include <array>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "nbv/core/point_cloud.hpp"
#include "nbv/core/types.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/trajectory/time_parameterisation.hpp"
#include "nbv/sensor/depth_image.hpp"
#include "sensor_msgs/msg/dds_/CameraInfo_.h"
#include "sensor_msgs/msg/dds_/Image_.h"
#include "geometry_msgs/msg/dds_/Pose_.h"
#include "octomap_msgs/msg/dds_/Octomap_.h"
#include "sensor_msgs/msg/dds_/JointState_.h"
#include "sensor_msgs/msg/dds_/PointCloud2_.h"
#include "tf2_msgs/msg/dds_/TFMessage_.h"
#include "trajectory_msgs/msg/dds_/JointTrajectory_.h"

namespace nbv::ros2 {

// ROS time is the system clock (rclcpp's RCL_ROS_TIME without /clock): seconds since the epoch.
double now();
builtin_interfaces_msg_dds__Time_ toStamp(double seconds);
double seconds(const builtin_interfaces_msg_dds__Time_& t);

// Storage an outgoing sample points into: strings and sequences stay where they were put.
class SampleStorage {
 public:
  char* text(const std::string& s);
  template <class T>
  T* array(std::vector<T> values) {
    auto& slot = arrays_.emplace_back(std::make_shared<std::vector<T>>(std::move(values)));
    return static_cast<std::vector<T>*>(slot.get())->data();
  }

 private:
  std::deque<std::string> texts_;
  std::deque<std::shared_ptr<void>> arrays_;
};

// A sample of type T and the storage its pointers refer to.
template <class T>
struct Outgoing {
  T msg{};
  SampleStorage storage;
};

template <class Seq, class T>
void fill(Seq& seq, SampleStorage& storage, std::vector<T> values) {
  seq._length = seq._maximum = static_cast<std::uint32_t>(values.size());
  seq._buffer = values.empty() ? nullptr : storage.array(std::move(values));
  seq._release = false;
}

// A cloud as it came off the wire, owned: the fields the conversion needs and the bytes.
struct CloudFrame {
  double stamp = 0;
  std::string frame_id;
  std::uint32_t width = 0, height = 0, point_step = 0, row_step = 0;
  bool big_endian = false;
  struct Field {
    std::string name;
    std::uint32_t offset;
    std::uint8_t datatype;
  };
  std::vector<Field> fields;
  std::vector<std::uint8_t> data;
};
CloudFrame toCloudFrame(const sensor_msgs_msg_dds__PointCloud2_& msg);

// The finite points of the cloud (float32 or float64 x, y, z) mapped into the world by T_W_P,
// rays from origin_W; `non_finite` counts the points left out (a depth camera's no return).
// InputError naming the frame for a cloud without x/y/z, a big-endian cloud, or data shorter
// than row_step x height.
PointCloud toWorldCloud(const CloudFrame& cloud, const Isometry3& T_W_P, const Vec3& origin_W,
                        std::size_t* non_finite = nullptr);

// A depth image as it came off the wire, owned (the view's data points into `data`).
struct DepthFrame {
  double stamp = 0;
  sensor::DepthImageView view;
  std::vector<std::uint8_t> data;
};
std::unique_ptr<DepthFrame> toDepthFrame(const sensor_msgs_msg_dds__Image_& msg);
sensor::CameraInfoView toCameraInfo(const sensor_msgs_msg_dds__CameraInfo_& msg);

// A depth image (16UC1 or 32FC1) in frame_id and its CameraInfo (plumb_bob, no distortion,
// R = identity), as a depth camera driver publishes them; K and P row-major.
std::unique_ptr<Outgoing<sensor_msgs_msg_dds__Image_>> imageMessage(const std::string& encoding, std::uint32_t width,
                                                                    std::uint32_t height, std::uint32_t step,
                                                                    bool big_endian, std::vector<std::uint8_t> data,
                                                                    const std::string& frame_id, double stamp);
std::unique_ptr<Outgoing<sensor_msgs_msg_dds__CameraInfo_>> cameraInfoMessage(std::uint32_t width, std::uint32_t height,
                                                                              const std::array<double, 9>& K,
                                                                              const std::array<double, 12>& P,
                                                                              const std::string& frame_id, double stamp);

// points_P (in the frame frame_id) as a dense float32 x/y/z PointCloud2.
std::unique_ptr<Outgoing<sensor_msgs_msg_dds__PointCloud2_>> cloudMessage(const std::vector<Vec3f>& points_P,
                                                                          const std::string& frame_id, double stamp);

std::unique_ptr<Outgoing<sensor_msgs_msg_dds__JointState_>> jointStateMessage(const std::vector<std::string>& names,
                                                                              const VectorX& q, const VectorX& qd,
                                                                              double stamp);

// One transform (parent -> child at stamp); the TFMessage of several.
struct StampedTransform {
  std::string parent, child;
  double stamp = 0;
  Isometry3 T_parent_child = Isometry3::Identity();
};
std::unique_ptr<Outgoing<tf2_msgs_msg_dds__TFMessage_>> tfMessage(const std::vector<StampedTransform>& transforms);
std::vector<StampedTransform> fromTfMessage(const tf2_msgs_msg_dds__TFMessage_& msg);

// A timed path as a JointTrajectory for a joint trajectory controller: points[1..] (points[0] is
// where the arm is), header.stamp = 0 ("start now"); with `with_start` points[0] too (MoveIt's
// convention, for a caller that checks the whole path); as the ROS 1 node's toJointTrajectory.
// The message's strings and sequences live in `storage`.
void fillJointTrajectory(trajectory_msgs_msg_dds__JointTrajectory_& msg, SampleStorage& storage,
                         const trajectory::Trajectory& traj, const std::vector<std::string>& joint_names,
                         bool with_start = false);
std::unique_ptr<Outgoing<trajectory_msgs_msg_dds__JointTrajectory_>> jointTrajectoryMessage(
    const trajectory::Trajectory& traj, const std::vector<std::string>& joint_names);
// T as geometry_msgs/Pose.
geometry_msgs_msg_dds__Pose_ toPose(const Isometry3& T);
// The strings in `storage`, as a sequence of C strings.
template <class Seq>
void fillStrings(Seq& seq, SampleStorage& storage, const std::vector<std::string>& names) {
  std::vector<char*> ptrs;
  for (const std::string& n : names) ptrs.push_back(storage.text(n));
  fill(seq, storage, std::move(ptrs));
}

// The map as octomap_msgs/Octomap (binary, id "OcTree"), payload from OctoMap's
// OcTree::writeBinaryData: octomap_msgs::binaryMapToMsg's bytes for the same tree.
std::unique_ptr<Outgoing<octomap_msgs_msg_dds__Octomap_>> octomapMessage(const map::OccupancyMap& map,
                                                                        const std::string& frame_id, double stamp);

}  // namespace nbv::ros2
