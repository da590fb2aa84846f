// Mean stress tensor of every particle from its contact forces (thesis
// eq. 2.3) and its principal values and directions.
#pragma once
#include <array>
#include <vector>

#include "core/vec3.hpp"
#include "state/state.hpp"

namespace lab::micro {

// One contact seen from one particle: the force the particle receives, and the
// branch vector from its centre to the contact point.
struct ContactArm {
  Vec3 force;   // N, on the particle
  Vec3 branch;  // m, x^c - x^p
};

// Contact point of a sphere pair: on the line of centres, in the middle of the
// overlap, x^c = x_i + (r_i - delta/2) n with n = (x_j - x_i)/|x_j - x_i|.
Vec3 contact_point(const Vec3& xi, double ri, const Vec3& xj, double rj);

// Sphere-wall contacts reconstructed from the geometry with the engine's
// frictionless wall law (lib/dem/engine.cpp: k = E r, F = k delta, along the
// wall normal). Calls f(particle, wall, arm) for each touching pair.
template <class F>
void for_each_wall_contact(const State& s, F&& f) {
  const auto& P = s.particles;
  for (int w = 0; w < Walls::count; ++w) {
    const int ax = Walls::axis(w);
    const double inward = Walls::is_max(w) ? -1.0 : 1.0;
    for (size_t p = 0; p < P.size(); ++p) {
      const double r = P.radius[p];
      const double delta = r - inward * (P.position[p][ax] - s.walls.position[w]);
      if (delta <= 0) continue;
      ContactArm a;
      a.force[ax] = inward * s.material.young * r * delta;
      a.branch[ax] = -inward * (r - 0.5 * delta);
      f(p, w, a);
    }
  }
}

struct ParticleStress {
  // Row-major 3x3 per particle (9N values), compression positive:
  //   sigma^p = -(1/V^p) sum_c f^c (x) (x^c - x^p)
  // i.e. eq. 2.3 with the sign of the soil-mechanics convention (a sphere
  // squeezed between two contacts has f^c pointing inward, against the branch
  // vector, and gets a positive stress). tr(sigma^p) V^p = -sum_c f^c . l^c.
  std::vector<double> tensor;
  // Principal values of the symmetric part, sigma_1 >= sigma_2 >= sigma_3 (3N).
  std::vector<double> principal;
  // Unit principal directions, direction[9p + 3k + i] = component i of the
  // direction of principal value k (rows in the order of `principal`).
  std::vector<double> direction;
  std::vector<double> volume;  // m^3, 4/3 pi r^3

  double sigma1(size_t p) const { return principal[3 * p]; }
  Vec3 major(size_t p) const { return {direction[9 * p], direction[9 * p + 1], direction[9 * p + 2]}; }
  double trace(size_t p) const { return tensor[9 * p] + tensor[9 * p + 4] + tensor[9 * p + 8]; }
};

// Eq. 2.3 over the interparticle contacts of the state and, when
// `with_walls`, the sphere-wall contacts (without them the particles along
// the walls look unloaded on their wall side).
ParticleStress particle_stress(const State& s, bool with_walls = true);

// Eigen-decomposition of a symmetric 3x3 (row-major): values descending,
// directions as rows. Deterministic (Eigen's direct solver).
void principal_stresses(const double* sym, double* values, double* directions);

}  // namespace lab::micro
