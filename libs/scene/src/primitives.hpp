#pragma once
// Triangulation of the scene file's primitive shapes, in the primitive's own frame. Private to
// the scene module: the loader applies the pose afterwards.

#include <vector>

#include "nbv/scene/scene.hpp"

namespace nbv::scene::detail {

/// Appends triangles of `src` (already in the target frame) to `dst`.
void append(TriangleMesh& dst, const TriangleMesh& src);
/// Applies T to every vertex.
void transform(TriangleMesh& mesh, const Isometry3& T);

/// Closed box centred at the origin with full extents `size`.
TriangleMesh makeBox(const Vec3& size);
/// Box with the given min/max corners (axis-aligned in the primitive frame).
TriangleMesh makeBoxCorners(const Vec3& lo, const Vec3& hi);
/// Closed cylinder along z, centred at the origin.
TriangleMesh makeCylinder(double radius, double height, int segments);
/// Closed cone along z: base disc at z = -height/2, apex at z = +height/2.
TriangleMesh makeCone(double radius, double height, int segments);
/// UV sphere centred at the origin.
TriangleMesh makeSphere(double radius, int segments);
/// Box open at +z: outer extents `size`, side walls `wall` thick, floor `bottom` thick.
TriangleMesh makeOpenBox(const Vec3& size, double wall, double bottom);
/// Hollow prism open at +z over a convex counter-clockwise polygon `base` (outer outline, in the
/// xy plane), walls `wall` thick, z from -height/2 to +height/2, a floor `bottom` thick when > 0.
/// The inner outline is the outer one offset inwards by `wall`; returns false when the walls are
/// too thick for the polygon (the inner outline would vanish or turn inside out).
bool makeOpenPrism(const std::vector<Eigen::Vector2d>& base, double height, double wall,
                   double bottom, TriangleMesh& out);

/// True when the polygon is convex and counter-clockwise (no three consecutive collinear points).
bool isConvexCcw(const std::vector<Eigen::Vector2d>& poly);

}  // namespace nbv::scene::detail
