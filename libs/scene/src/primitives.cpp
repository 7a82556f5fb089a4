#include "primitives.hpp"

#include <cmath>

namespace nbv::scene::detail {

namespace {
constexpr double kPi = 3.14159265358979323846;

int addVertex(TriangleMesh& m, double x, double y, double z) {
  m.vertices_W.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  return static_cast<int>(m.vertices_W.size()) - 1;
}
void addTri(TriangleMesh& m, int a, int b, int c) { m.triangles.emplace_back(a, b, c); }
// Quad a-b-c-d counter-clockwise seen from outside.
void addQuad(TriangleMesh& m, int a, int b, int c, int d) {
  addTri(m, a, b, c);
  addTri(m, a, c, d);
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
}  // namespace

void append(TriangleMesh& dst, const TriangleMesh& src) {
  const int offset = static_cast<int>(dst.vertices_W.size());
  dst.vertices_W.insert(dst.vertices_W.end(), src.vertices_W.begin(), src.vertices_W.end());
  for (const auto& t : src.triangles) dst.triangles.emplace_back(t + Eigen::Vector3i::Constant(offset));
}

void transform(TriangleMesh& mesh, const Isometry3& T) {
  const Eigen::Isometry3f Tf = T.cast<float>();
  for (auto& v : mesh.vertices_W) v = Tf * v;
}

TriangleMesh makeBoxCorners(const Vec3& lo, const Vec3& hi) {
  TriangleMesh m;
  // Vertex i has x from bit 0, y from bit 1, z from bit 2.
  for (int i = 0; i < 8; ++i)
    addVertex(m, (i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  addQuad(m, 0, 2, 3, 1);  // -z
  addQuad(m, 4, 5, 7, 6);  // +z
  addQuad(m, 0, 1, 5, 4);  // -y
  addQuad(m, 2, 6, 7, 3);  // +y
  addQuad(m, 0, 4, 6, 2);  // -x
  addQuad(m, 1, 3, 7, 5);  // +x
  return m;
}

TriangleMesh makeBox(const Vec3& size) { return makeBoxCorners(-0.5 * size, 0.5 * size); }

TriangleMesh makeCylinder(double radius, double height, int segments) {
  TriangleMesh m;
  const double h = 0.5 * height;
  const int cb = addVertex(m, 0, 0, -h), ct = addVertex(m, 0, 0, h);
  std::vector<int> bot(segments), top(segments);
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * kPi * i / segments;
    bot[i] = addVertex(m, radius * std::cos(a), radius * std::sin(a), -h);
    top[i] = addVertex(m, radius * std::cos(a), radius * std::sin(a), h);
  }
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    addQuad(m, bot[i], bot[j], top[j], top[i]);
    addTri(m, cb, bot[j], bot[i]);
    addTri(m, ct, top[i], top[j]);
  }
  return m;
}

TriangleMesh makeCone(double radius, double height, int segments) {
  TriangleMesh m;
  const double h = 0.5 * height;
  const int cb = addVertex(m, 0, 0, -h), apex = addVertex(m, 0, 0, h);
  std::vector<int> bot(segments);
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * kPi * i / segments;
    bot[i] = addVertex(m, radius * std::cos(a), radius * std::sin(a), -h);
  }
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    addTri(m, bot[i], bot[j], apex);
    addTri(m, cb, bot[j], bot[i]);
  }
  return m;
}

TriangleMesh makeSphere(double radius, int segments) {
  TriangleMesh m;
  const int rings = std::max(2, segments / 2);
  const int south = addVertex(m, 0, 0, -radius), north = addVertex(m, 0, 0, radius);
  std::vector<std::vector<int>> ring(rings - 1, std::vector<int>(segments));
  for (int r = 1; r < rings; ++r) {
    const double phi = -0.5 * kPi + kPi * r / rings;
    for (int i = 0; i < segments; ++i) {
      const double a = 2 * kPi * i / segments;
      ring[r - 1][i] = addVertex(m, radius * std::cos(phi) * std::cos(a),
                                 radius * std::cos(phi) * std::sin(a), radius * std::sin(phi));
    }
  }
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    addTri(m, south, ring[0][j], ring[0][i]);
    addTri(m, north, ring[rings - 2][i], ring[rings - 2][j]);
    for (int r = 0; r + 1 < rings - 1; ++r) addQuad(m, ring[r][i], ring[r][j], ring[r + 1][j], ring[r + 1][i]);
  }
  return m;
}

TriangleMesh makeOpenBox(const Vec3& size, double wall, double bottom) {
  const Vec3 h = 0.5 * size;
  TriangleMesh m = makeBoxCorners(Vec3(-h.x(), -h.y(), -h.z()), Vec3(h.x(), h.y(), -h.z() + bottom));
  const double z0 = -h.z() + bottom, z1 = h.z();
  // Two long walls over the full x extent, two short ones between them: no overlapping volume.
  append(m, makeBoxCorners(Vec3(-h.x(), -h.y(), z0), Vec3(h.x(), -h.y() + wall, z1)));
  append(m, makeBoxCorners(Vec3(-h.x(), h.y() - wall, z0), Vec3(h.x(), h.y(), z1)));
  append(m, makeBoxCorners(Vec3(-h.x(), -h.y() + wall, z0), Vec3(-h.x() + wall, h.y() - wall, z1)));
  append(m, makeBoxCorners(Vec3(h.x() - wall, -h.y() + wall, z0), Vec3(h.x(), h.y() - wall, z1)));
  return m;
}

bool isConvexCcw(const std::vector<Eigen::Vector2d>& poly) {
  const std::size_t n = poly.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e0 = poly[(i + 1) % n] - poly[i];
    const Eigen::Vector2d e1 = poly[(i + 2) % n] - poly[(i + 1) % n];
    if (cross2(e0, e1) <= 1e-12) return false;
  }
  return true;
}

bool makeOpenPrism(const std::vector<Eigen::Vector2d>& base, double height, double wall,
                   double bottom, TriangleMesh& out) {
  const std::size_t n = base.size();
  if (!isConvexCcw(base)) return false;
  // Inner outline: each edge's line moved inwards (to its left) by `wall`, adjacent lines
  // intersected. For a convex polygon the result is convex with the same edge directions unless
  // the walls are too thick.
  std::vector<Eigen::Vector2d> inner(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t ip = (i + n - 1) % n;
    const Eigen::Vector2d d0 = (base[i] - base[ip]).normalized();
    const Eigen::Vector2d d1 = (base[(i + 1) % n] - base[i]).normalized();
    const Eigen::Vector2d p0 = base[ip] + wall * Eigen::Vector2d(-d0.y(), d0.x());
    const Eigen::Vector2d p1 = base[i] + wall * Eigen::Vector2d(-d1.y(), d1.x());
    const double denom = cross2(d0, d1);
    const double s = cross2(p1 - p0, d1) / denom;
    inner[i] = p0 + s * d0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d eo = base[(i + 1) % n] - base[i];
    const Eigen::Vector2d ei = inner[(i + 1) % n] - inner[i];
    if (eo.dot(ei) <= 0 || ei.norm() < 1e-9) return false;
  }
  if (!isConvexCcw(inner)) return false;

  TriangleMesh m;
  const double zb = -0.5 * height, zt = 0.5 * height;
  const double zf = bottom > 0 ? zb + bottom : zb;  // inner floor height
  std::vector<int> ob(n), ot(n), ib(n), it(n);
  for (std::size_t i = 0; i < n; ++i) {
    ob[i] = addVertex(m, base[i].x(), base[i].y(), zb);
    ot[i] = addVertex(m, base[i].x(), base[i].y(), zt);
    ib[i] = addVertex(m, inner[i].x(), inner[i].y(), zf);
    it[i] = addVertex(m, inner[i].x(), inner[i].y(), zt);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    addQuad(m, ob[i], ob[j], ot[j], ot[i]);  // outer wall, facing out
    addQuad(m, ib[j], ib[i], it[i], it[j]);  // inner wall, facing the hollow
    addQuad(m, ot[i], ot[j], it[j], it[i]);  // rim on top of the wall
  }
  if (bottom > 0) {
    // Underside over the whole outline and the inner floor, as triangle fans (convex).
    for (std::size_t i = 1; i + 1 < n; ++i) {
      addTri(m, ob[0], ob[i + 1], ob[i]);
      addTri(m, ib[0], ib[i], ib[i + 1]);
    }
  } else {
    // No floor: close the bottom of the walls with a ring so the shell stays watertight.
    for (std::size_t i = 0; i < n; ++i) addQuad(m, ob[(i + 1) % n], ob[i], ib[i], ib[(i + 1) % n]);
  }
  append(out, m);
  return true;
}

}  // namespace nbv::scene::detail
