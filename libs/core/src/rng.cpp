#include "nbv/core/rng.hpp"

namespace nbv {

Vec3 Rng::unitVector() {
  // Normalised Gaussian triples are uniform on the sphere; reject the (vanishing) near-zero case.
  for (;;) {
    Vec3 v(normal(0, 1), normal(0, 1), normal(0, 1));
    const double n = v.norm();
    if (n > 1e-9) return v / n;
  }
}

}  // namespace nbv
