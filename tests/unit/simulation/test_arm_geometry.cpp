// The robot's links as the simulated camera sees them (issue 21): exact ray casts of the arm's
// primitives, checked against the one point-in-shape rule of shape_geometry.hpp.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "nbv/core/rng.hpp"
#include "nbv/robot/shape_geometry.hpp"
#include "nbv/simulation/arm_geometry.hpp"

using namespace nbv;
using robot::geom::WorldShape;

namespace {

bool inside(const WorldShape& s, const Vec3& p) { return robot::geom::shapeAabbOverlap(s, p, p); }

WorldShape randomShape(Rng& rng, int type) {
  WorldShape s;
  s.type = static_cast<WorldShape::Type>(type);
  s.a = Vec3(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
  s.b = s.a + Vec3(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
  s.radius = rng.uniform(0.03, 0.12);
  s.R = Quat(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized().toRotationMatrix();
  s.half = Vec3(rng.uniform(0.02, 0.15), rng.uniform(0.02, 0.15), rng.uniform(0.02, 0.15));
  robot::geom::computeAabb(s);
  return s;
}

}  // namespace

TEST(ArmGeometry, RayCastsFindTheFirstSurfacePointOfEachPrimitive) {
  Rng rng(17);
  int hits = 0, misses = 0;
  for (int type = 0; type < 3; ++type)
    for (int i = 0; i < 400; ++i) {
      const WorldShape s = randomShape(rng, type);
      Vec3 o;
      do o = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)); while (inside(s, o));
      // Aim near the shape so that about half the rays hit.
      const Vec3 target = s.a + Vec3(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
      const Vec3 u = (target - o).normalized();
      const double t = simulation::ArmGeometry::rayShape(s, o, u);
      if (std::isfinite(t)) {
        ++hits;
        ASSERT_GT(t, 0);
        EXPECT_TRUE(inside(s, o + (t + 1e-6) * u)) << "type " << type << " t " << t;
        // Nothing of the shape before the hit.
        for (double x = 0; x < t - 1e-6; x += 0.002) ASSERT_FALSE(inside(s, o + x * u)) << "type " << type << " at " << x;
      } else {
        ++misses;
        for (double x = 0; x < 3.0; x += 0.002) ASSERT_FALSE(inside(s, o + x * u)) << "type " << type << " at " << x;
      }
    }
  EXPECT_GT(hits, 200);
  EXPECT_GT(misses, 200);
}

TEST(ArmGeometry, CastRaysKeepsTheNearerHitAndSkipsShapesAroundTheOrigin) {
  const robot::RobotModel robot(robot::loadRobotConfig(std::string(NBV_SOURCE_DIR) + "/robots/ur10e.yaml"),
                                Isometry3::Identity());
  const VectorX q = VectorX::Zero(robot.dof());
  const simulation::ArmGeometry arm(robot, q);
  ASSERT_EQ(arm.shapes().size(), robot.collisionShapes().size());
  // Rays from 2 m in front of the base towards each shape's centre hit it, no farther than it.
  const Vec3f o(2.0f, 0.3f, 0.4f);
  std::vector<Vec3f> dirs;
  for (const auto& s : arm.shapes()) dirs.push_back((s.a.cast<float>() - o).normalized());
  std::vector<float> t(dirs.size(), std::numeric_limits<float>::infinity());
  std::vector<unsigned char> hit(dirs.size(), 0);
  arm.castRays(o, dirs.data(), dirs.size(), t.data(), hit.data());
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    EXPECT_EQ(hit[i], 1) << i;
    EXPECT_LE(t[i], (arm.shapes()[i].a.cast<float>() - o).norm() + 1e-4f) << i;
  }
  // A scene surface nearer than the arm keeps its distance and the pixel is not the arm's.
  std::vector<float> near(dirs.size(), 0.5f);
  std::vector<unsigned char> none(dirs.size(), 0);
  arm.castRays(o, dirs.data(), dirs.size(), near.data(), none.data());
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    EXPECT_EQ(near[i], 0.5f);
    EXPECT_EQ(none[i], 0);
  }
  // From inside a capsule's body (outside both cap spheres), looking along its axis: the cap's
  // sphere is entered from inside the capsule, which is no surface; the capsule is not seen.
  WorldShape cap;
  cap.type = WorldShape::Type::Capsule;
  cap.a = Vec3(0, 0, 0);
  cap.b = Vec3(0.6, 0, 0);
  cap.radius = 0.07;
  robot::geom::computeAabb(cap);
  const simulation::ArmGeometry alone({cap});
  const Vec3f mid(0.3f, 0, 0), along(1, 0, 0);
  float td = std::numeric_limits<float>::infinity();
  unsigned char hd = 0;
  alone.castRays(mid, &along, 1, &td, &hd);
  EXPECT_EQ(hd, 0);
  EXPECT_TRUE(std::isinf(td));
}
