#include "edit/pores.hpp"

#include "geom/pore_network.hpp"
#include "geom/regular_triangulation.hpp"

namespace lab {

std::vector<PoreSphere> inscribed_pores(const State& s) {
  const auto t = geom::build_regular_triangulation(s.particles.position, s.particles.radius);
  const auto g = geom::pore_geometry(t, s.particles.position, s.particles.radius);
  std::vector<PoreSphere> out(g.pore_radius.size());
  for (size_t c = 0; c < out.size(); ++c) out[c] = {g.pore_center[c], g.pore_radius[c]};
  return out;
}

}  // namespace lab
