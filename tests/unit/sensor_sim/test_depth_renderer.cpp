#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "nbv/sensor_sim/depth_renderer.hpp"
#ifdef NBV_TEST_WITH_MAP
#include "nbv/map/occupancy_map.hpp"
#endif
#ifdef NBV_TEST_WITH_ROBOT
#include "nbv/robot/robot_model.hpp"
#endif

using namespace nbv;
using namespace nbv::sensor_sim;
namespace fs = std::filesystem;

namespace {

/// A 20 x 20 m wall whose near face is the plane x = x_face, seen by a camera at the origin
/// looking along world +x.
scene::Scene wallAt(double x_face) {
  scene::TriangleMesh m;
  m.name = "wall";
  const float x = static_cast<float>(x_face);
  m.vertices_W = {Vec3f(x, -10, -10), Vec3f(x, 10, -10), Vec3f(x, 10, 10), Vec3f(x, -10, 10)};
  m.triangles = {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 2, 3)};
  scene::Scene s;
  s.name = "wall";
  s.meshes.push_back(m);
  s.exploration_volume = Aabb{Vec3(0, -1, -1), Vec3(5, 1, 1)};
  return s;
}

Isometry3 lookingAlongX() {
  Isometry3 T = Isometry3::Identity();
  Mat3 R;
  R.col(0) = -Vec3::UnitY();  // image right
  R.col(1) = -Vec3::UnitZ();  // image down
  R.col(2) = Vec3::UnitX();   // optical axis
  T.linear() = R;
  return T;
}

DepthNoise noiseOff() {
  DepthNoise n;
  n.enabled = false;
  return n;
}

}  // namespace

TEST(DepthNoise, SigmaModel) {
  const DepthNoise n;
  EXPECT_TRUE(n.enabled);
  EXPECT_NEAR(n.sigma(0.4), 0.0012, 1e-15);
  EXPECT_NEAR(n.sigma(1.0), 0.0012 + 0.0019 * 0.36, 1e-15);
  const DepthNoise m = loadDepthNoise(YamlReader::fromString("enabled: false\na_m: 0.002\n", "n.yaml"));
  EXPECT_FALSE(m.enabled);
  EXPECT_DOUBLE_EQ(m.a_m, 0.002);
  EXPECT_THROW(loadDepthNoise(YamlReader::fromString("sigma: 1\n", "n.yaml")), InputError);
}

TEST(DepthRenderer, PlaneAtOneMetreWithoutNoiseIsExact) {
  const scene::RayCaster rc(wallAt(1.0));
  const auto intr = sensor::CameraIntrinsics::defaults();
  const DepthRenderer r(rc, intr, noiseOff(), 2);
  Rng rng(1);
  const Frame f = r.render(lookingAlongX(), rng);
  ASSERT_EQ(f.depth.width, 640);
  ASSERT_EQ(f.depth.height, 480);
  EXPECT_EQ(f.depth.validCount(), 640u * 480u);
  ASSERT_EQ(f.cloud.size(), 640u * 480u);
  EXPECT_TRUE(f.cloud.origin_W.isZero());
  for (float d : f.depth.depth_m) ASSERT_NEAR(d, 1.0, 1e-3);
  for (const auto& p : f.cloud.points_W) ASSERT_NEAR(p.x(), 1.0, 1e-3);
  // Pixel (0, 0) is top-left: world +y (left of the view) and +z (up).
  const Vec3f& first = f.cloud.points_W.front();
  EXPECT_GT(first.y(), 0.5f);
  EXPECT_GT(first.z(), 0.35f);
  // The image corners span the field of view.
  EXPECT_NEAR(first.y(), std::tan(29.0 * M_PI / 180.0) * (1 - 1.0 / 640), 1e-3);
}

TEST(DepthRenderer, NoiseMatchesTheAxialModel) {
  const scene::RayCaster rc(wallAt(1.0));
  const DepthNoise noise;
  const DepthRenderer r(rc, sensor::CameraIntrinsics::defaults(), noise, 2);
  Rng rng(42);
  const Frame f = r.render(lookingAlongX(), rng);
  ASSERT_EQ(f.cloud.size(), 640u * 480u);
  double sum = 0, sum2 = 0;
  for (float d : f.depth.depth_m) {
    sum += d;
    sum2 += static_cast<double>(d) * d;
  }
  const double n = static_cast<double>(f.depth.depth_m.size());
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.0, 0.002);
  EXPECT_NEAR(sd, noise.sigma(1.0), 0.12 * noise.sigma(1.0)) << "sd " << sd;
  // Noise moves points along their rays, so the world x spreads the same way.
  double sx = 0;
  for (const auto& p : f.cloud.points_W) sx += p.x();
  EXPECT_NEAR(sx / n, 1.0, 0.002);
}

TEST(DepthRenderer, NoReturnGivesNoPoint) {
  const auto intr = sensor::CameraIntrinsics::defaults();
  Rng rng(3);
  {  // Nothing in view.
    const scene::RayCaster rc(wallAt(-2.0));
    const Frame f = DepthRenderer(rc, intr, DepthNoise{}, 1).render(lookingAlongX(), rng);
    EXPECT_EQ(f.cloud.size(), 0u);
    EXPECT_EQ(f.depth.validCount(), 0u);
  }
  {  // Beyond the far limit.
    const scene::RayCaster rc(wallAt(3.6));
    const Frame f = DepthRenderer(rc, intr, DepthNoise{}, 1).render(lookingAlongX(), rng);
    EXPECT_EQ(f.cloud.size(), 0u);
  }
  {  // Nearer than the near limit.
    const scene::RayCaster rc(wallAt(0.25));
    const Frame f = DepthRenderer(rc, intr, DepthNoise{}, 1).render(lookingAlongX(), rng);
    EXPECT_EQ(f.cloud.size(), 0u);
  }
  {  // At 3.4 m the centre is in range but the corners (longer rays, same depth) too: all in.
    const scene::RayCaster rc(wallAt(3.4));
    const Frame f = DepthRenderer(rc, intr, noiseOff(), 1).render(lookingAlongX(), rng);
    EXPECT_EQ(f.cloud.size(), 640u * 480u);
    for (const auto& p : f.cloud.points_W) ASSERT_FALSE(p.isZero());
  }
}

namespace {
/// The wall of wallAt(x_face), only where world y <= 0: the right half of the image of a camera
/// looking along +x (image right is world -y); the left half sees nothing (sky).
scene::Scene halfWallAt(double x_face) {
  scene::Scene s = wallAt(x_face);
  const float x = static_cast<float>(x_face);
  s.meshes[0].vertices_W = {Vec3f(x, -10, -10), Vec3f(x, 0, -10), Vec3f(x, 0, 10), Vec3f(x, -10, 10)};
  return s;
}
}  // namespace

TEST(DepthRenderer, NoReturnRaysExactlyForTheNoHitPixelsAtMaxRange) {
  const auto intr = sensor::CameraIntrinsics::fromFov(64, 48, 58.0, 45.0);
  const Isometry3 T = lookingAlongX();
  const scene::RayCaster rc(halfWallAt(2.0));
  Rng a(5), b(5);
  const Frame off = DepthRenderer(rc, intr, noiseOff(), 1).render(T, a);
  EXPECT_TRUE(off.cloud.no_return_W.empty()) << "sensor.no_return: ignore adds no rays";
  const Frame on = DepthRenderer(rc, intr, noiseOff(), 1, true).render(T, b);
  // The returns are the same with or without the option.
  ASSERT_EQ(on.cloud.points_W.size(), off.cloud.points_W.size());
  ASSERT_GT(on.cloud.points_W.size(), 0u);
  // One ray per pixel without a return, in pixel order, along that pixel's ray, at depth max range.
  std::size_t k = 0;
  for (int v = 0; v < intr.height; ++v)
    for (int u = 0; u < intr.width; ++u) {
      if (on.depth.at(u, v) > 0) continue;
      ASSERT_LT(k, on.cloud.no_return_W.size());
      const Vec3 p_C = T.inverse() * on.cloud.no_return_W[k++].cast<double>();
      EXPECT_NEAR(p_C.z(), intr.max_range_m, 1e-4) << u << "," << v;
      const Vec3 ray = intr.pixelRay(u, v);  // z = 1, as the renderer casts it
      EXPECT_NEAR(p_C.x() / p_C.z(), ray.x(), 1e-5);
      EXPECT_NEAR(p_C.y() / p_C.z(), ray.y(), 1e-5);
    }
  EXPECT_EQ(k, on.cloud.no_return_W.size());
  EXPECT_EQ(on.cloud.no_return_W.size() + on.cloud.points_W.size(), std::size_t(intr.width) * intr.height);
  // Every no-return ray is in the sky half (world y > 0), none behind the wall.
  for (const auto& p : on.cloud.no_return_W) EXPECT_GT(p.y(), 0.0f);

  Rng c(5);
  {  // Beyond the far limit: every pixel, at max range (not at the wall behind it).
    const scene::RayCaster far(wallAt(3.6));
    const Frame f = DepthRenderer(far, intr, noiseOff(), 1, true).render(T, c);
    EXPECT_EQ(f.cloud.points_W.size(), 0u);
    ASSERT_EQ(f.cloud.no_return_W.size(), std::size_t(intr.width) * intr.height);
    for (const auto& p : f.cloud.no_return_W) EXPECT_NEAR(p.x(), intr.max_range_m, 1e-4);
  }
  {  // Nearer than the near limit: the surface hides what is behind it; no ray is cleared.
    const scene::RayCaster near(wallAt(0.25));
    const Frame f = DepthRenderer(near, intr, noiseOff(), 1, true).render(T, c);
    EXPECT_EQ(f.cloud.points_W.size(), 0u);
    EXPECT_EQ(f.cloud.no_return_W.size(), 0u);
  }
}

#ifdef NBV_TEST_WITH_MAP
// End to end, renderer to map: with sensor.no_return clear_to_max_range the sky half of the view
// becomes free space up to the sensor's range and nothing there is occupied; with ignore it stays
// unknown. The wall half is the same either way. Both map backends.
TEST(DepthRenderer, NoReturnRaysClearTheSkyInTheMapOnlyWhenAskedTo) {
  const auto intr = sensor::CameraIntrinsics::fromFov(64, 48, 58.0, 45.0);
  const Isometry3 T = lookingAlongX();
  const scene::RayCaster rc(halfWallAt(2.0));
  const Aabb volume{Vec3(0.6, -0.4, -0.2), Vec3(1.8, 0.4, 0.2)};
  const Vec3 sky(1.2, 0.2, 0.0), behind_wall_ray(1.2, -0.2, 0.0);
  for (const std::string backend : {"fast", "octomap"}) {
    map::MapConfig mc;
    mc.backend = backend;
    mc.resolution_m = 0.05;
    for (const bool clear : {false, true}) {
      Rng rng(5);
      const Frame f = DepthRenderer(rc, intr, noiseOff(), 1, clear).render(T, rng);
      auto m = map::makeOccupancyMap(mc, volume);
      m->integrate(f.cloud);
      EXPECT_EQ(m->stateAt(behind_wall_ray), map::VoxelState::Free) << backend;
      EXPECT_EQ(m->stateAt(sky), clear ? map::VoxelState::Free : map::VoxelState::Unknown) << backend << " " << clear;
      const map::VoxelGrid& g = m->explorationGrid();
      std::size_t occupied_in_sky = 0;
      for (std::size_t i = 0; i < g.count(); ++i) {
        const map::VoxelIndex v = g.fromLinear(i);
        occupied_in_sky += g.center(v).y() > 0.05 && m->state(v) == map::VoxelState::Occupied;
      }
      EXPECT_EQ(occupied_in_sky, 0u) << backend;
    }
  }
}
#endif

namespace {
/// A plane x = x_face seen through a FrameGeometry (for the "nearer wins" rule).
struct PlaneGeometry : FrameGeometry {
  double x_face;
  explicit PlaneGeometry(double x) : x_face(x) {}
  void castRays(const Vec3f& o, const Vec3f* d, std::size_t n, float* t_hit, unsigned char* hit) const override {
    for (std::size_t i = 0; i < n; ++i) {
      if (d[i].x() <= 0) continue;
      const float t = static_cast<float>((x_face - o.x()) / d[i].x());
      if (t > 0 && t < t_hit[i]) t_hit[i] = t, hit[i] = 1;
    }
  }
};
}  // namespace

TEST(DepthRenderer, FrameGeometryIsCastWithTheSceneAndTheNearerWins) {
  const auto intr = sensor::CameraIntrinsics::fromFov(64, 48, 58.0, 45.0);
  const scene::RayCaster rc(wallAt(2.0));
  const DepthRenderer r(rc, intr, noiseOff(), 2);
  Rng a(1), b(1), c(1);
  const PlaneGeometry nearer(1.0), behind(3.0);
  const Frame f = r.render(lookingAlongX(), a, &nearer);
  EXPECT_EQ(f.geometry_pixels, std::size_t(intr.width) * intr.height);
  ASSERT_EQ(f.cloud.size(), std::size_t(intr.width) * intr.height);
  for (const auto& p : f.cloud.points_W) ASSERT_NEAR(p.x(), 1.0, 1e-4);
  const Frame g = r.render(lookingAlongX(), b, &behind);
  EXPECT_EQ(g.geometry_pixels, 0u);
  for (const auto& p : g.cloud.points_W) ASSERT_NEAR(p.x(), 2.0, 1e-4);
  EXPECT_EQ(r.render(lookingAlongX(), c).geometry_pixels, 0u);
}

TEST(DepthRenderer, SameSeedSameCloudForAnyThreadCount) {
  const scene::Scene s = scene::loadScene("shelf_cabinet");
  const scene::RayCaster rc(s);
  const auto intr = sensor::CameraIntrinsics::fromFov(160, 120, 58, 45);
  const Isometry3 T = makeIsometry(Vec3(0.3, 0.17, 1.2), Quat(Eigen::AngleAxisd(0.6, Vec3::UnitY())) *
                                                             Quat(lookingAlongX().rotation()));
  Rng a(5), b(5), c(6);
  const Frame f1 = DepthRenderer(rc, intr, DepthNoise{}, 1).render(T, a);
  const Frame f2 = DepthRenderer(rc, intr, DepthNoise{}, 2).render(T, b);
  const Frame f3 = DepthRenderer(rc, intr, DepthNoise{}, 2).render(T, c);
  ASSERT_GT(f1.cloud.size(), 1000u);
  ASSERT_EQ(f1.cloud.size(), f2.cloud.size());
  EXPECT_EQ(f1.cloud.points_W, f2.cloud.points_W);
  EXPECT_EQ(f1.depth.depth_m, f2.depth.depth_m);
  EXPECT_NE(f1.depth.depth_m, f3.depth.depth_m);
  // A second frame from the same generator gets fresh noise.
  const Frame f4 = DepthRenderer(rc, intr, DepthNoise{}, 1).render(T, a);
  EXPECT_NE(f1.depth.depth_m, f4.depth.depth_m);
  // Noise off: the seed does not matter.
  Rng d(1), e(2);
  const Frame g1 = DepthRenderer(rc, intr, noiseOff(), 2).render(T, d);
  const Frame g2 = DepthRenderer(rc, intr, noiseOff(), 1).render(T, e);
  EXPECT_EQ(g1.cloud.points_W, g2.cloud.points_W);
}

TEST(DepthPng, WritesMillimetres) {
  DepthImage img;
  img.width = 3;
  img.height = 2;
  img.depth_m = {0.0f, 1.0f, 1.2345f, 3.5f, 0.3f, 0.0f};
  const std::string path = (fs::temp_directory_path() / "nbv_depth_test.png").string();
  writeDepthPng(path, img);
  std::unique_ptr<FILE, int (*)(FILE*)> fp(std::fopen(path.c_str(), "rb"), &std::fclose);
  ASSERT_TRUE(fp);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  ASSERT_FALSE(setjmp(png_jmpbuf(png)));
  png_init_io(png, fp.get());
  png_read_info(png, info);
  EXPECT_EQ(png_get_image_width(png, info), 3u);
  EXPECT_EQ(png_get_image_height(png, info), 2u);
  EXPECT_EQ(png_get_bit_depth(png, info), 16);
  EXPECT_EQ(png_get_color_type(png, info), PNG_COLOR_TYPE_GRAY);
  std::vector<png_byte> rows(3 * 2 * 2);
  png_bytep ptrs[2] = {rows.data(), rows.data() + 6};
  png_read_image(png, ptrs);
  png_destroy_read_struct(&png, &info, nullptr);
  std::vector<int> mm;
  for (int i = 0; i < 6; ++i) mm.push_back(rows[2 * i] << 8 | rows[2 * i + 1]);
  EXPECT_EQ(mm, (std::vector<int>{0, 1000, 1235, 3500, 300, 0}));
  fs::remove(path);
  EXPECT_THROW(writeDepthPng("/nonexistent_dir/x.png", img), InputError);
}

#ifdef NBV_TEST_WITH_ROBOT
TEST(DepthRenderer, StartConfigurationSeesPartOfTheExplorationVolume) {
  for (const auto& name : scene::builtinSceneNames()) {
    SCOPED_TRACE(name);
    const scene::Scene s = scene::loadScene(name);
    const robot::RobotModel model(robot::loadRobotConfig(s.robot.robot_file), s.robot.T_W_B);
    scene::checkStartJoints(s, model.dof());
    const VectorX q = Eigen::Map<const VectorX>(s.robot.start_joints.data(), model.dof());
    ASSERT_TRUE(model.withinLimits(q));
    const Isometry3 T_W_C = model.cameraPose(q);
    // The camera itself stands outside the volume, in front of the arm.
    EXPECT_FALSE(s.exploration_volume.contains(T_W_C.translation())) << formatPose(T_W_C);
    const scene::RayCaster rc(s);
    Rng rng(1);
    const Frame f = DepthRenderer(rc, sensor::CameraIntrinsics::defaults(), DepthNoise{}, 0).render(T_W_C, rng);
    std::size_t inside = 0;
    for (const auto& p : f.cloud.points_W) inside += s.exploration_volume.contains(p.cast<double>()) ? 1 : 0;
    // Most of the image lands in the volume, but the view does not cover all of it.
    EXPECT_GT(inside, f.cloud.size() / 2) << formatPose(T_W_C);
    EXPECT_GT(inside, 50000u);
    const sensor::Frustum frustum(sensor::CameraIntrinsics::defaults(), T_W_C);
    int corners_in_view = 0;
    for (int c = 0; c < 8; ++c) {
      const Aabb& v = s.exploration_volume;
      const Vec3 corner((c & 1) ? v.max.x() : v.min.x(), (c & 2) ? v.max.y() : v.min.y(),
                        (c & 4) ? v.max.z() : v.min.z());
      corners_in_view += frustum.contains(corner) ? 1 : 0;
    }
    EXPECT_LT(corners_in_view, 8);
  }
}
#endif

// The renderer checks the camera and noise it is given in code, naming the section and key.
TEST(DepthRenderer, ChecksItsOwnConfig) {
  const scene::RayCaster rc(wallAt(1.0));
  auto intr = sensor::CameraIntrinsics::defaults();
  intr.width = 0;
  try {
    DepthRenderer(rc, intr, noiseOff(), 1);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(m.find("camera") != std::string::npos && m.find("width") != std::string::npos) << m;
  }
  DepthNoise noise;
  noise.a_m = -1;
  try {
    DepthRenderer(rc, sensor::CameraIntrinsics::defaults(), noise, 1);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(m.find("noise") != std::string::npos && m.find("a_m") != std::string::npos) << m;
  }
}
