// Small builders shared by the tests.
#pragma once
#include <cstdlib>
#include <string>

#include "state/state.hpp"

namespace labtest {

// A state with the given spheres (zero velocity) inside fixed walls at +-half.
inline lab::State spheres(const std::vector<lab::Vec3>& x, const std::vector<double>& r, double half) {
  lab::State s;
  s.particles.resize(x.size());
  for (size_t p = 0; p < x.size(); ++p) {
    s.particles.id[p] = static_cast<int64_t>(p);
    s.particles.position[p] = x[p];
    s.particles.radius[p] = r[p];
  }
  for (int w = 0; w < 6; ++w) {
    s.walls.position[w] = lab::Walls::is_max(w) ? half : -half;
    s.walls.mode[w] = lab::WallMode::Fixed;
  }
  s.reference_length = {2 * half, 2 * half, 2 * half};
  return s;
}

// Directory of the built tools (set by `make test`).
inline std::string bin(const std::string& tool) {
  const char* d = std::getenv("LAB_BIN");
  return std::string(d ? d : "bin") + "/" + tool;
}

}  // namespace labtest
