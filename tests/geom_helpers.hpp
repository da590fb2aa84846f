// Sphere clouds shared by the geometry tests (triangulation, pore network,
// transport): FCC lattices and random non-overlapping packings.
#pragma once
#include <cmath>
#include <random>
#include <vector>

#include "core/vec3.hpp"

namespace labtest {

struct Cloud {
  std::vector<lab::Vec3> x;
  std::vector<double> r;
};

// FCC lattice of n x n x n cubic cells of edge a (all corner and face points
// inside [0, n a]^3), touching spheres of radius a / (2 sqrt 2); centres
// jittered by up to `jitter` R per coordinate.
inline Cloud fcc(int n, double a, double jitter, unsigned seed) {
  using lab::Vec3;
  Cloud c;
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double R = a / (2.0 * std::sqrt(2.0));
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int k = 0; k <= n; ++k)
        for (const Vec3& b : basis) {
          const Vec3 p = Vec3{double(i), double(j), double(k)} + b;
          if (p.x > n || p.y > n || p.z > n) continue;
          c.x.push_back(p * a + Vec3{u(g), u(g), u(g)} * (jitter * R));
          c.r.push_back(R);
        }
  return c;
}

// Up to n non-overlapping spheres, centres uniform in [lo, hi]^3, radii
// uniform in [rmin, rmax] (random sequential addition, 200 n tries).
inline Cloud random_packing(int n, double lo, double hi, double rmin, double rmax, unsigned seed) {
  Cloud c;
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(lo, hi), ur(rmin, rmax);
  for (int tries = 0; static_cast<int>(c.x.size()) < n && tries < 200 * n; ++tries) {
    const lab::Vec3 p{u(g), u(g), u(g)};
    const double rp = ur(g);
    bool ok = true;
    for (size_t q = 0; q < c.x.size() && ok; ++q) ok = norm(p - c.x[q]) >= rp + c.r[q];
    if (ok) {
      c.x.push_back(p);
      c.r.push_back(rp);
    }
  }
  return c;
}

}  // namespace labtest
