// Pair lists (lib/dem/neighbors.hpp): the two Verlet levels agree.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <random>

#include "dem/neighbors.hpp"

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
