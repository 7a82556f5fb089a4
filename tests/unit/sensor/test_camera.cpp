#include <gtest/gtest.h>

#include <cmath>

#include "nbv/core/error.hpp"
#include "nbv/sensor/camera.hpp"

using namespace nbv;
using namespace nbv::sensor;

namespace {
constexpr double kPi = 3.14159265358979323846;
double deg(double d) { return d * kPi / 180.0; }
}  // namespace

TEST(Camera, DefaultsAreDocumented) {
  const CameraIntrinsics c = CameraIntrinsics::defaults();
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_NEAR(c.hfovRad(), deg(58), 1e-12);
  EXPECT_NEAR(c.vfovRad(), deg(45), 1e-12);
  EXPECT_DOUBLE_EQ(c.min_range_m, 0.3);
  EXPECT_DOUBLE_EQ(c.max_range_m, 3.5);
  EXPECT_NEAR(c.fx, 320.0 / std::tan(deg(29)), 1e-9);
}

TEST(Camera, FovEdgesMapToImageBorders) {
  const CameraIntrinsics c = CameraIntrinsics::defaults();
  const double th = std::tan(deg(29)), tv = std::tan(deg(22.5));
  // A point on the right edge of the horizontal FOV lands on u = width, the left one on u = 0.
  auto pr = c.project(Vec3(th * 2.0, 0, 2.0));
  ASSERT_TRUE(pr);
  EXPECT_NEAR(pr->x(), 640.0, 1e-9);
  EXPECT_NEAR(pr->y(), 240.0, 1e-9);
  auto pl = c.project(Vec3(-th, 0, 1.0));
  ASSERT_TRUE(pl);
  EXPECT_NEAR(pl->x(), 0.0, 1e-9);
  auto pb = c.project(Vec3(0, tv, 1.0));  // y down: bottom edge is v = height
  ASSERT_TRUE(pb);
  EXPECT_NEAR(pb->y(), 480.0, 1e-9);
  auto pt = c.project(Vec3(0, -tv, 1.0));
  ASSERT_TRUE(pt);
  EXPECT_NEAR(pt->y(), 0.0, 1e-9);
  EXPECT_FALSE(c.project(Vec3(0, 0, -1)));
  EXPECT_FALSE(c.project(Vec3(0, 0, 0)));
}

TEST(Camera, PixelRayRoundTripsThroughProject) {
  const CameraIntrinsics c = CameraIntrinsics::fromFov(64, 48, 70, 50);
  for (int v : {0, 13, 47})
    for (int u : {0, 31, 63}) {
      const Vec3 r = c.pixelRay(u, v);
      EXPECT_DOUBLE_EQ(r.z(), 1.0);
      const auto p = c.project(3.0 * r);
      ASSERT_TRUE(p);
      EXPECT_NEAR(p->x(), u + 0.5, 1e-9);
      EXPECT_NEAR(p->y(), v + 0.5, 1e-9);
    }
}

TEST(Frustum, ContainsRespectsImageAndDepthRange) {
  const CameraIntrinsics c = CameraIntrinsics::defaults();
  // Camera at (1, 2, 3) looking along world +x: C z = W x, C x = W -y, C y = W -z.
  Isometry3 T_W_C = Isometry3::Identity();
  Mat3 R;
  R.col(0) = -Vec3::UnitY();
  R.col(1) = -Vec3::UnitZ();
  R.col(2) = Vec3::UnitX();
  T_W_C.linear() = R;
  T_W_C.translation() = Vec3(1, 2, 3);
  const Frustum f(c, T_W_C);
  EXPECT_TRUE(f.contains(Vec3(2, 2, 3)));
  EXPECT_FALSE(f.contains(Vec3(1.2, 2, 3)));   // nearer than 0.3 m
  EXPECT_FALSE(f.contains(Vec3(4.6, 2, 3)));   // farther than 3.5 m
  EXPECT_FALSE(f.contains(Vec3(0, 2, 3)));     // behind
  const double th = std::tan(deg(29));
  EXPECT_TRUE(f.contains(Vec3(3, 2 - 0.99 * th * 2, 3)));
  EXPECT_FALSE(f.contains(Vec3(3, 2 - 1.01 * th * 2, 3)));
  EXPECT_TRUE(f.containsCameraPoint(Vec3(0, 0, 1)));
  const Aabb box = f.boundingBox();
  EXPECT_NEAR(box.min.x(), 1.3, 1e-9);
  EXPECT_NEAR(box.max.x(), 4.5, 1e-9);
  EXPECT_NEAR(box.max.y(), 2 + 3.5 * th, 1e-9);
  EXPECT_TRUE(box.contains(Vec3(2, 2, 3)));
}

TEST(Camera, LoadIntrinsicsFromYaml) {
  auto r = YamlReader::fromString("width: 320\nheight: 240\nfx: 300\nfy: 310\nmax_range_m: 2\n", "cam.yaml");
  CameraIntrinsics c = loadIntrinsics(r);
  EXPECT_EQ(c.width, 320);
  EXPECT_DOUBLE_EQ(c.fy, 310);
  EXPECT_DOUBLE_EQ(c.cx, 160);
  EXPECT_DOUBLE_EQ(c.max_range_m, 2);
  c = loadIntrinsics(YamlReader::fromString("hfov_deg: 90\nvfov_deg: 60\n", "cam.yaml"));
  EXPECT_NEAR(c.hfovRad(), deg(90), 1e-12);
  EXPECT_NEAR(c.fx, 320.0, 1e-9);

  auto err = [](const std::string& text) -> std::string {
    try {
      loadIntrinsics(YamlReader::fromString(text, "cam.yaml"));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(err("fx: 300\nfy: 300\nhfov_deg: 50\n").find("hfov_deg"), std::string::npos);
  EXPECT_NE(err("focal: 3\n").find("focal"), std::string::npos);
  EXPECT_NE(err("width: 0\n").find("width"), std::string::npos);
  EXPECT_NE(err("fx: -1\nfy: 300\n").find("fx"), std::string::npos);
  EXPECT_NE(err("min_range_m: 2\nmax_range_m: 1\n").find("max_range_m"), std::string::npos);
  EXPECT_NE(err("hfov_deg: 190\n").find("hfov_deg"), std::string::npos);
  EXPECT_NE(err("fx: 300\n").find("fy"), std::string::npos);
}
