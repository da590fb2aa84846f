// Verlet pair list built with a uniform cell grid: O(N) detection. A pair
// (i < j) is listed when the gap between the spheres is below the skin; the
// list is rebuilt when particles, radii or walls have moved enough that an
// unlisted pair could touch (see Engine::needs_rebuild). Pairs are sorted by
// (i, j); each particle also gets the list of pairs it belongs to as the
// second member, so per-particle sums visit partners in increasing index order
// whatever the list history (bit-reproducible continuation after a reload).
#pragma once
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace lab {

struct PairList {
  std::vector<int32_t> i, j;        // pair members, i < j, sorted by (i, j)
  std::vector<int32_t> first;       // pairs with member i = p are [first[p], first[p+1])
  std::vector<int32_t> as_j_start;  // pairs with member j = p: as_j[as_j_start[p] .. as_j_start[p+1])
  std::vector<int32_t> as_j;        // pair indices, increasing i within each p
  size_t size() const { return i.size(); }
};

// Builds `out` for the spheres (position, radius) with gap < skin. `lo`/`hi`
// bound the region used for the cell grid (particles outside are clamped to
// the border cells, which keeps the search exact).
void build_pair_list(const std::vector<Vec3>& position, const std::vector<double>& radius, double skin,
                     const Vec3& lo, const Vec3& hi, PairList& out);

// The pairs of `candidates` whose gap is below `skin` (a second, tighter
// Verlet level: refreshing it is a pass over the candidates, no grid), with
// the same ordering and transpose as build_pair_list.
void filter_pair_list(const PairList& candidates, const std::vector<Vec3>& position,
                      const std::vector<double>& radius, double skin, PairList& out);

}  // namespace lab
