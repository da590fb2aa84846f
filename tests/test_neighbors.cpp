// Pair lists (lib/dem/neighbors.hpp): the two Verlet levels agree.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <random>

#include "dem/engine.hpp"
#include "dem/neighbors.hpp"
#include "test_helpers.hpp"

using namespace lab;

// The refreshed list (candidates within the wide skin, filtered to the
// narrow one) is exactly the list built from scratch with the narrow skin:
// same pairs, same order, same transpose, whatever the thread count (the
// threads filter blocks of particles and the blocks are closed up).
TEST(Neighbors, FilteredListEqualsTheListBuiltAtTheNarrowSkin) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 3000;  // above kParallelMin candidates: the threaded path
  std::vector<Vec3> x(n);
  std::vector<double> r(n);
  for (int p = 0; p < n; ++p) {
    x[p] = {u(rng), u(rng), u(rng)};
    r[p] = 0.02 + 0.03 * u(rng);
  }
  const Vec3 lo{0, 0, 0}, hi{1, 1, 1};
  PairList narrow, wide;
  build_pair_list(x, r, 0.002, lo, hi, narrow);
  build_pair_list(x, r, 0.02, lo, hi, wide);
  ASSERT_GT(wide.size(), narrow.size());
  ASSERT_GT(narrow.size(), 1000u);
  // The transpose itself: particle p's entries are its pairs as second
  // member, each once, in increasing first member.
  std::vector<int> seen(narrow.size(), 0);
  for (int p = 0; p < n; ++p)
    for (int32_t q = narrow.as_j_start[p]; q < narrow.as_j_start[p + 1]; ++q) {
      const int32_t c = narrow.as_j[q];
      ++seen[c];
      EXPECT_EQ(narrow.j[c], p);
      if (q > narrow.as_j_start[p]) {
        EXPECT_LT(narrow.i[narrow.as_j[q - 1]], narrow.i[c]);
      }
    }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(narrow.size()));
  const int saved = omp_get_max_threads();
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    PairList out;
    filter_pair_list(wide, x, r, 0.002, out);
    EXPECT_EQ(out.i, narrow.i) << threads << " threads";
    EXPECT_EQ(out.j, narrow.j) << threads << " threads";
    EXPECT_EQ(out.first, narrow.first) << threads << " threads";
    EXPECT_EQ(out.as_j_start, narrow.as_j_start) << threads << " threads";
    EXPECT_EQ(out.as_j, narrow.as_j) << threads << " threads";
  }
  omp_set_num_threads(saved);
}

// A gap-graded set (fines and coarse grains 8-12 times larger, several
// radius classes of the grid) and a few spheres outside the binned region
// (clamped to the border cells): the list holds exactly the pairs that a
// test of every pair finds, in (i, j) order.
TEST(Neighbors, GapGradedListEqualsTheBruteForceList) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 2500;
  std::vector<Vec3> x(n);
  std::vector<double> r(n);
  for (int p = 0; p < n; ++p) {
    x[p] = {u(rng), u(rng), 1.2 * u(rng) - 0.1};  // some below and above the region in z
    r[p] = p % 40 == 0 ? 0.08 + 0.04 * u(rng) : 0.010 + 0.006 * u(rng);
  }
  const double skin = 0.003;
  PairList list;
  build_pair_list(x, r, skin, {0, 0, 0}, {1, 1, 1}, list);
  std::vector<int32_t> bi, bj;
  for (int32_t i = 0; i < n; ++i)
    for (int32_t j = i + 1; j < n; ++j) {
      const double reach = r[i] + r[j] + skin;
      if (norm2(x[j] - x[i]) < reach * reach) {
        bi.push_back(i);
        bj.push_back(j);
      }
    }
  ASSERT_GT(bi.size(), 800u);
  int coarse_fine = 0;  // the pairs a grid sized by the fines alone would miss
  for (size_t c = 0; c < bi.size(); ++c) coarse_fine += (bi[c] % 40 == 0) != (bj[c] % 40 == 0);
  ASSERT_GT(coarse_fine, 300);
  EXPECT_EQ(list.i, bi);
  EXPECT_EQ(list.j, bj);
}

// A gas of spheres flying at a speed that crosses the least skin (a tenth
// of the smallest radius) in about 4 steps, as the free fines of a
// gap-graded packing do: the skins grow with the motion, so the list is
// rebuilt far less often than the least skin would need, and every pair
// that touches after any step is among the evaluated pairs.
TEST(Neighbors, AdaptedSkinsKeepEveryTouchingPairListed) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int m = 12;  // m^3 spheres on a lattice of spacing a
  const double a = 3e-4, rmin = 0.5e-4, half = m * a / 2;
  const std::vector<Vec3> x = labtest::cell_centres(m, a);
  std::vector<double> r;
  for (size_t p = 0; p < x.size(); ++p) r.push_back(rmin * (1.3 + 0.3 * u(rng)));
  State s = labtest::spheres(x, r, half);
  Engine e(s);
  const double least_skin = e.skin();
  ASSERT_GE(least_skin, 0.1 * rmin);
  const double speed = least_skin / 2 / (4 * e.timestep());  // half the least skin in 4 steps
  for (auto& v : s.particles.velocity) v = Vec3{u(rng), u(rng), u(rng)} * (speed / std::sqrt(3.0));
  const int steps = 2000;
  const Vec3 lo{-half, -half, -half}, hi{half, half, half};
  int64_t touching = 0, missing = 0;
  for (int k = 0; k < steps; ++k) {
    e.step();
    PairList overlapping;  // gap below 0: the pairs that touch
    build_pair_list(s.particles.position, s.particles.radius, 0.0, lo, hi, overlapping);
    const PairList& listed = e.pairs();
    for (size_t c = 0; c < overlapping.size(); ++c) {
      const int32_t i = overlapping.i[c], j = overlapping.j[c];
      const auto begin = listed.j.begin() + listed.first[i], end = listed.j.begin() + listed.first[i + 1];
      missing += !std::binary_search(begin, end, j);
    }
    touching += overlapping.size();
  }
  EXPECT_GT(touching, 2000);  // collisions happen: the check is not empty
  EXPECT_EQ(missing, 0);
  // At the least skin the fastest sphere would force a rebuild every ~4
  // steps, 500 in all; the skins grown to the motion (to the cap, 10 times
  // the least) need about 70.
  EXPECT_LT(e.rebuild_count(), 100);
  EXPECT_GT(e.skin(), 2 * least_skin);
  EXPECT_LE(e.skin(), *std::min_element(r.begin(), r.end()));  // at most the smallest radius
}
