#pragma once
// The node's pure parts: conversions between ROS messages and the engine's types, the joint
// path's time parameterisation, the config merge. No node handle, no network: unit-tested without
// a roscore (test/test_conversions.cpp).

#include <XmlRpcValue.h>
#include <geometry_msgs/Pose.h>
#include <nav_msgs/Path.h>
#include <octomap_msgs/Octomap.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <trajectory_msgs/JointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

#include "nbv/core/point_cloud.hpp"
#include "nbv/core/types.hpp"
#include "nbv/exploration/records.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/sensor/camera.hpp"
#include "nbv/trajectory/time_parameterisation.hpp"

namespace nbv::ros_node {

geometry_msgs::Pose toPose(const Isometry3& T);
Isometry3 toIsometry(const geometry_msgs::Pose& p);

/// The finite points of a PointCloud2 (float32 or float64 x, y, z fields) mapped into the world by
/// T_W_P (the cloud's frame), with the ray origin origin_W. `non_finite` counts the points left out
/// (NaN or infinite: a depth camera's "no return"). InputError when the cloud has no x/y/z fields.
PointCloud toWorldCloud(const sensor_msgs::PointCloud2& msg, const Isometry3& T_W_P, const Vec3& origin_W,
                        std::size_t* non_finite = nullptr);

/// A depth image as the map's cloud, with depth_image_proc's point_cloud_xyz semantics: 16UC1 in
/// millimetres with 0 = no return, 32FC1 in metres with NaN (or +-inf) = no return; a finite
/// 32FC1 depth <= 0 is no return too (a ray of length 0 or behind the camera). The pixel (u, v)
/// with depth z is ((u - cx) z / fx, (v - cy) z / fy, z) in the image's optical frame, intrinsics
/// from the CameraInfo's K, mapped into the world by T_W_O, rays from T_W_O's origin.
/// @param no_return_depth_m  > 0: every no-return pixel adds its ray's end at this depth to
///        PointCloud::no_return_W (sensor.no_return: clear_to_max_range with the camera's
///        max_range_m); 0: no-return pixels add nothing
/// @param no_return  counts the no-return pixels (may be null)
/// @throws InputError naming the frame on another encoding, a CameraInfo whose size differs from
///         the image's or whose fx, fy are not > 0, binning or a region of interest (not
///         supported), or data shorter than step x height
PointCloud depthImageToWorldCloud(const sensor_msgs::Image& image, const sensor_msgs::CameraInfo& info,
                                  const Isometry3& T_W_O, double no_return_depth_m,
                                  std::size_t* no_return = nullptr);

/// The limits a trajectory stays within: velocity_scale x the velocity limits (URDF, tightened by
/// the robot file), acceleration_scale x the robot file's acceleration limits. InputError naming
/// `~velocity_scale` / `~acceleration_scale` for a scale outside (0, 1], and naming robot_file and
/// `joint_limits.<joint>.acceleration` for a joint without an acceleration limit.
trajectory::JointLimits scaledLimits(const std::vector<std::string>& joint_names, const VectorX& velocity_limits,
                                     const VectorX& acceleration_limits, double velocity_scale,
                                     double acceleration_scale, const std::string& robot_file);

/// A timed path (nbv::trajectory::parameterise) as a JointTrajectory for a joint trajectory
/// controller: points[1..] (points[0], at t = 0, is where the arm is, which the controller takes
/// as the start itself), each with positions, velocities and accelerations, the last at rest;
/// with `with_start`, points[0] too (MoveIt's convention, for a caller that checks or replans the
/// whole path). header.stamp = 0: "start now".
trajectory_msgs::JointTrajectory toJointTrajectory(const trajectory::Trajectory& traj,
                                                   const std::vector<std::string>& joint_names,
                                                   bool with_start = false);

/// `overrides` merged over `base` (YAML text each; maps merged key by key, recursively, anything
/// else replaced), as YAML text. Empty text = an empty map. InputError naming `what` when either is
/// not a YAML map.
std::string mergeYaml(const std::string& base, const std::string& overrides, const std::string& what);

/// A parameter-server value (e.g. the node's ~config namespace) as YAML text.
std::string toYaml(const XmlRpc::XmlRpcValue& value);

/// The map on octomap_msgs/Octomap (binary: max-likelihood free/occupied, id "OcTree"), payload
/// from OctoMap's own OcTree::writeBinaryData, exactly what octomap_msgs::binaryMapToMsg gives for
/// the same tree.
octomap_msgs::Octomap toOctomapMsg(const map::OccupancyMap& map, const std::string& frame_id);

/// RViz markers of one iteration (namespaces: "occupied", "free", "unknown" voxels of the
/// exploration volume as CUBE_LISTs, "clusters" centroids, "candidates" arrows coloured by score
/// (blue low .. red high), "chosen" view and "frustum" LINE_LIST of the chosen view).
/// `free_and_unknown` adds the two voxel lists that are large on fine maps.
visualization_msgs::MarkerArray iterationMarkers(const map::OccupancyMap& map,
                                                 const exploration::IterationRecord* record,
                                                 const sensor::CameraIntrinsics& camera, const std::string& frame_id,
                                                 bool free_and_unknown);

/// The executed camera path of an iteration (its optical centre and orientation along the joints).
nav_msgs::Path cameraPath(const std::vector<Isometry3>& poses, const std::string& frame_id);

}  // namespace nbv::ros_node
