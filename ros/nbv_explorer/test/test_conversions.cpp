// The node's pure parts (src/conversions.hpp), without a roscore: PointCloud2 to the engine's
// cloud, the trajectory against the scaled velocity and acceleration limits, the config merge, the Octomap message
// decoded by OctoMap itself, the markers.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <ros/time.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>

#include "conversions.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/yaml.hpp"
#include "nbv/io/engine_config.hpp"

namespace nbv::ros_node {
namespace {

sensor_msgs::PointCloud2 cloud(const std::vector<Vec3>& pts, bool float64 = false) {
  sensor_msgs::PointCloud2 msg;
  msg.header.frame_id = "camera";
  sensor_msgs::PointCloud2Modifier mod(msg);
  const auto type = float64 ? sensor_msgs::PointField::FLOAT64 : sensor_msgs::PointField::FLOAT32;
  mod.setPointCloud2Fields(3, "x", 1, type, "y", 1, type, "z", 1, type);
  mod.resize(pts.size());
  if (float64) {
    sensor_msgs::PointCloud2Iterator<double> x(msg, "x"), y(msg, "y"), z(msg, "z");
    for (const Vec3& p : pts) *x = p.x(), *y = p.y(), *z = p.z(), ++x, ++y, ++z;
  } else {
    sensor_msgs::PointCloud2Iterator<float> x(msg, "x"), y(msg, "y"), z(msg, "z");
    for (const Vec3& p : pts) *x = float(p.x()), *y = float(p.y()), *z = float(p.z()), ++x, ++y, ++z;
  }
  return msg;
}

TEST(Conversions, CloudIntoTheWorldWithoutItsNonFinitePoints) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(1, 2, 3);
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix();
  for (bool f64 : {false, true}) {
    std::size_t bad = 0;
    const PointCloud pc = toWorldCloud(cloud({{1, 0, 0}, {nan, 0, 0}, {0, 0, 2}}, f64), T, Vec3(1, 2, 3), &bad);
    EXPECT_EQ(bad, 1u);
    ASSERT_EQ(pc.size(), 2u);
    EXPECT_NEAR(pc.points_W[0].x(), 1.0f, 1e-6);  // x rotated onto y
    EXPECT_NEAR(pc.points_W[0].y(), 3.0f, 1e-6);
    EXPECT_NEAR(pc.points_W[1].z(), 5.0f, 1e-6);
    EXPECT_EQ(pc.origin_W, Vec3(1, 2, 3));
  }
  std::size_t bad = 0;
  EXPECT_TRUE(toWorldCloud(cloud({{nan, nan, nan}, {nan, 1, 1}}), T, Vec3::Zero(), &bad).empty());
  EXPECT_EQ(bad, 2u);
  sensor_msgs::PointCloud2 no_xyz;
  no_xyz.header.frame_id = "cam";
  EXPECT_THROW(toWorldCloud(no_xyz, T, Vec3::Zero()), InputError);
  sensor_msgs::PointCloud2 short_data = cloud({{1, 0, 0}, {0, 1, 0}});
  short_data.data.resize(short_data.data.size() / 2);
  EXPECT_THROW(toWorldCloud(short_data, T, Vec3::Zero()), InputError);
}

TEST(Conversions, TrajectoryCarriesPositionsVelocitiesAccelerationsWithinTheScaledLimits) {
  const std::vector<std::string> names{"a", "b"};
  const VectorX vel = (VectorX(2) << 2.0, 1.0).finished(), acc = (VectorX(2) << 4.0, 3.0).finished();
  const trajectory::JointLimits limits = scaledLimits(names, vel, acc, 0.5, 0.25, "arm.yaml");
  std::vector<VectorX> path{(VectorX(2) << 0, 0).finished(), (VectorX(2) << 1, 0.1).finished(),
                            (VectorX(2) << 1, 1.1).finished()};
  const trajectory_msgs::JointTrajectory t = toJointTrajectory(trajectory::parameterise(path, limits), names);
  EXPECT_EQ(t.joint_names, names);
  EXPECT_EQ(t.header.stamp, ros::Time(0));
  ASSERT_GE(t.points.size(), 4u);
  EXPECT_GT(t.points.front().time_from_start.toSec(), 0.0) << "the arm's own state is not sent";
  double prev = 0;
  for (const auto& p : t.points) {
    ASSERT_EQ(p.positions.size(), 2u);
    ASSERT_EQ(p.velocities.size(), 2u);
    ASSERT_EQ(p.accelerations.size(), 2u);
    EXPECT_GT(p.time_from_start.toSec(), prev);
    prev = p.time_from_start.toSec();
    for (std::size_t j = 0; j < 2; ++j) {
      EXPECT_LE(std::abs(p.velocities[j]), 0.5 * vel(Eigen::Index(j)) + 1e-9);
      EXPECT_LE(std::abs(p.accelerations[j]), 0.25 * acc(Eigen::Index(j)) + 1e-9);
    }
  }
  for (double v : t.points.back().velocities) EXPECT_EQ(v, 0.0);
  for (double a : t.points.back().accelerations) EXPECT_EQ(a, 0.0);
  EXPECT_EQ(t.points.back().positions, (std::vector<double>{1.0, 1.1}));

  EXPECT_THROW(scaledLimits(names, vel, acc, 1.5, 0.5, "arm.yaml"), InputError);
  EXPECT_THROW(scaledLimits(names, vel, acc, 0.5, 0.0, "arm.yaml"), InputError);
  const VectorX no_acc = (VectorX(2) << 4.0, std::numeric_limits<double>::infinity()).finished();
  try {
    scaledLimits(names, vel, no_acc, 0.5, 0.5, "arm.yaml");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("arm.yaml: joint_limits.b.acceleration"), std::string::npos) << e.what();
  }
}

sensor_msgs::CameraInfo cameraInfo(std::uint32_t w, std::uint32_t h) {
  sensor_msgs::CameraInfo info;
  info.width = w;
  info.height = h;
  info.K = {100.0, 0, 1.0, 0, 50.0, 0.5, 0, 0, 1};  // fx 100, cx 1, fy 50, cy 0.5
  return info;
}

template <typename T>
sensor_msgs::Image depthImage(const std::string& encoding, std::uint32_t w, std::uint32_t h, const std::vector<T>& d) {
  sensor_msgs::Image img;
  img.header.frame_id = "depth_optical";
  img.encoding = encoding;
  img.width = w;
  img.height = h;
  img.step = static_cast<std::uint32_t>(w * sizeof(T));
  img.data.resize(d.size() * sizeof(T));
  std::memcpy(img.data.data(), d.data(), img.data.size());
  return img;
}

TEST(Conversions, DepthImagesFollowDepthImageProcAndFeedNoReturnRays) {
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(0, 0, 1);
  const sensor_msgs::CameraInfo info = cameraInfo(3, 2);
  // 16UC1 in mm, 0 = no return. Pixel (u, v) = (2, 1) at 2 m: ((2 - 1) 2 / 100, (1 - 0.5) 2 / 50, 2).
  std::size_t missing = 0;
  const PointCloud mm = depthImageToWorldCloud(
      depthImage<std::uint16_t>("16UC1", 3, 2, {1000, 0, 1000, 1000, 1000, 2000}), info, T, 0.0, &missing);
  EXPECT_EQ(missing, 1u);
  ASSERT_EQ(mm.size(), 5u);
  EXPECT_TRUE(mm.no_return_W.empty()) << "no rays unless asked for";
  EXPECT_NEAR(mm.points_W[4].x(), 0.02, 1e-6);
  EXPECT_NEAR(mm.points_W[4].y(), 0.02, 1e-6);
  EXPECT_NEAR(mm.points_W[4].z(), 3.0, 1e-6);
  EXPECT_NEAR(mm.points_W[0].x(), -0.01, 1e-6);  // (0 - 1) 1 / 100
  EXPECT_EQ(mm.origin_W, Vec3(0, 0, 1));
  // 32FC1 in m, NaN = no return; with a no-return depth, its ray ends there.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const PointCloud m = depthImageToWorldCloud(depthImage<float>("32FC1", 3, 2, {1.0f, nan, 1.0f, 1.0f, 1.0f, 2.0f}),
                                              info, T, 3.5, &missing);
  EXPECT_EQ(missing, 1u);
  ASSERT_EQ(m.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR((m.points_W[i] - mm.points_W[i]).norm(), 0.0, 1e-6) << i;
  ASSERT_EQ(m.no_return_W.size(), 1u);
  EXPECT_NEAR(m.no_return_W[0].x(), 0.0, 1e-6);  // u = 1 = cx
  EXPECT_NEAR(m.no_return_W[0].y(), -0.5 / 50 * 3.5, 1e-6);
  EXPECT_NEAR(m.no_return_W[0].z(), 1.0 + 3.5, 1e-6);
  // Big-endian 16UC1 reads the same.
  sensor_msgs::Image be = depthImage<std::uint16_t>("16UC1", 3, 2, {1000, 0, 1000, 1000, 1000, 2000});
  for (std::size_t i = 0; i < be.data.size(); i += 2) std::swap(be.data[i], be.data[i + 1]);
  be.is_bigendian = 1;
  EXPECT_NEAR(depthImageToWorldCloud(be, info, T, 0.0).points_W[4].z(), 3.0, 1e-6);

  auto message = [&](const sensor_msgs::Image& img, const sensor_msgs::CameraInfo& ci) {
    try {
      depthImageToWorldCloud(img, ci, T, 0.0);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  const auto ok = depthImage<float>("32FC1", 3, 2, std::vector<float>(6, 1.0f));
  EXPECT_NE(message(depthImage<float>("rgb8", 3, 2, std::vector<float>(6)), info).find("encoding 'rgb8'"), std::string::npos);
  EXPECT_NE(message(ok, cameraInfo(4, 2)).find("CameraInfo is 4x2"), std::string::npos);
  sensor_msgs::CameraInfo uncalibrated = info;
  uncalibrated.K[0] = 0;
  EXPECT_NE(message(ok, uncalibrated).find("fx or fy"), std::string::npos);
  sensor_msgs::Image short_data = ok;
  short_data.data.resize(8);
  EXPECT_NE(message(short_data, info).find("depth_optical"), std::string::npos);
}

TEST(Conversions, OverridesMergeKeyByKeyAndReadThroughTheEngineConfig) {
  const std::string merged =
      mergeYaml("seed: 3\nstop: {max_iterations: 10, stall_iterations: 2}\n", "stop: {max_iterations: 4}\n", "node");
  const exploration::ExplorationConfig c = io::readExplorationConfig(YamlReader::fromString(merged, "merged"));
  EXPECT_EQ(c.seed, 3u);
  EXPECT_EQ(c.stop.max_iterations, 4);
  EXPECT_EQ(c.stop.stall_iterations, 2);
  EXPECT_EQ(mergeYaml("", "", "x"), "{}");
  EXPECT_THROW(mergeYaml("seed: 1", "[1, 2]", "goal"), InputError);
  EXPECT_THROW(mergeYaml("seed: [", "", "goal"), InputError);
  // A parameter-server struct as YAML, read like a file.
  XmlRpc::XmlRpcValue v;
  v["seed"] = 5;
  v["stop"]["max_iterations"] = 7;
  v["stop"]["score_threshold"] = 0.01;
  const exploration::ExplorationConfig p = io::readExplorationConfig(YamlReader::fromString(toYaml(v), "params"));
  EXPECT_EQ(p.seed, 5u);
  EXPECT_EQ(p.stop.max_iterations, 7);
  EXPECT_DOUBLE_EQ(p.stop.score_threshold, 0.01);
}

TEST(Conversions, OctomapMessageDecodesWithOctoMapToTheMapsVoxels) {
  ros::Time::init();
  map::MapConfig mc;
  mc.resolution_m = 0.05;
  const Aabb volume{Vec3(0, 0, 0), Vec3(0.5, 0.5, 0.5)};
  auto m = map::makeOccupancyMap(mc, volume);
  PointCloud pc;
  pc.origin_W = Vec3(0.25, 0.25, 0.02);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) pc.points_W.emplace_back(0.15f + 0.05f * i, 0.15f + 0.05f * j, 0.42f);
  m->integrate(pc);
  const octomap_msgs::Octomap msg = toOctomapMsg(*m, "world");
  EXPECT_TRUE(msg.binary);
  EXPECT_EQ(msg.id, "OcTree");
  EXPECT_EQ(msg.header.frame_id, "world");
  EXPECT_DOUBLE_EQ(msg.resolution, 0.05);
  // octomap_msgs::msgToMap for a binary message: readBinaryData of the payload.
  octomap::OcTree tree(msg.resolution);
  std::stringstream data(std::string(msg.data.begin(), msg.data.end()));
  tree.readBinaryData(data);
  std::size_t known = 0, occupied = 0;
  const map::VoxelGrid& g = m->explorationGrid();
  for (std::size_t i = 0; i < g.count(); ++i) {
    const Vec3 c = g.center(g.fromLinear(i));
    if (const octomap::OcTreeNode* n = tree.search(c.x(), c.y(), c.z())) {
      ++known;
      occupied += tree.isNodeOccupied(n) ? 1 : 0;
    }
  }
  EXPECT_EQ(known, m->stats().known());
  EXPECT_EQ(occupied, m->stats().occupied);
  EXPECT_GT(occupied, 0u);
}

TEST(Conversions, MarkersShowVoxelsByStateCandidatesAndTheChosenFrustum) {
  ros::Time::init();
  map::MapConfig mc;
  mc.resolution_m = 0.1;
  auto m = map::makeOccupancyMap(mc, Aabb{Vec3(0, 0, 0), Vec3(0.4, 0.4, 0.4)});
  exploration::IterationRecord rec;
  exploration::CandidateRecord a, b;
  a.score = 1;
  b.score = 0.5;
  b.candidate.T_W_C.translation() = Vec3(1, 0, 0);
  rec.candidates = {a, b};
  rec.chosen = 1;
  const sensor::CameraIntrinsics cam = sensor::CameraIntrinsics::defaults();
  const visualization_msgs::MarkerArray arr = iterationMarkers(*m, &rec, cam, "world", true);
  std::map<std::string, int> per_ns;
  for (const auto& mk : arr.markers) ++per_ns[mk.ns];
  EXPECT_EQ(per_ns["unknown"], 1);
  EXPECT_EQ(per_ns["candidates"], 3);  // DELETEALL + one arrow each
  const auto frustum = std::find_if(arr.markers.begin(), arr.markers.end(), [](auto& mk) { return mk.ns == "frustum"; });
  ASSERT_NE(frustum, arr.markers.end());
  EXPECT_EQ(frustum->points.size(), 16u);  // 4 edges from the apex + 4 of the far rectangle
  EXPECT_NEAR(frustum->points[0].x, 1.0, 1e-12);
  const auto unknown = std::find_if(arr.markers.begin(), arr.markers.end(), [](auto& mk) { return mk.ns == "unknown"; });
  EXPECT_EQ(unknown->points.size(), m->explorationGrid().count());
  // The best candidate is red, the other bluer.
  std::vector<const visualization_msgs::Marker*> arrows;
  for (const auto& mk : arr.markers)
    if (mk.ns == "candidates" && mk.action == visualization_msgs::Marker::ADD) arrows.push_back(&mk);
  ASSERT_EQ(arrows.size(), 2u);
  EXPECT_GT(arrows[0]->color.r, 0.99f);
  EXPECT_LT(arrows[1]->color.r, arrows[0]->color.r);
}

}  // namespace
}  // namespace nbv::ros_node
