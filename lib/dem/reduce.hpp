// Sums whose value does not depend on the thread count: the index range is cut
// into fixed blocks, each block is summed serially, and block sums are added in
// block order. Every reduction that feeds back into the physics (wall forces,
// F_unb stopping tests) goes through here, so runs are reproducible for any
// number of threads.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace lab {

inline constexpr size_t kReduceBlock = 2048;
// Loops shorter than this run on one thread: a parallel region costs a few
// microseconds, and much more when the cores are oversubscribed.
inline constexpr int64_t kParallelMin = 1000;

template <class F>
double deterministic_sum(size_t n, F&& term) {
  const size_t blocks = (n + kReduceBlock - 1) / kReduceBlock;
  if (blocks <= 1) {
    double s = 0.0;
    for (size_t i = 0; i < n; ++i) s += term(i);
    return s;
  }
  std::vector<double> partial(blocks, 0.0);
#pragma omp parallel for schedule(static) if (n >= size_t(kParallelMin))
  for (size_t b = 0; b < blocks; ++b) {
    double s = 0.0;
    const size_t end = (b + 1) * kReduceBlock < n ? (b + 1) * kReduceBlock : n;
    for (size_t i = b * kReduceBlock; i < end; ++i) s += term(i);
    partial[b] = s;
  }
  double s = 0.0;
  for (double p : partial) s += p;
  return s;
}

}  // namespace lab
