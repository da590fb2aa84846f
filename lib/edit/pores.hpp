// The pores of sec. 4.6.2 for erode --add-rattlers: one per tetrahedron of the
// regular triangulation of the particles (lib/geom), with the centre and
// radius of its largest inscribed sphere overlapping none of the
// triangulated spheres (geom::pore_geometry).
#pragma once
#include <vector>

#include "edit/erode.hpp"
#include "state/state.hpp"

namespace lab {

std::vector<PoreSphere> inscribed_pores(const State& s);

}  // namespace lab
