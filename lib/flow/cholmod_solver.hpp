// Sparse symmetric positive definite solver: CHOLMOD supernodal Cholesky with
// METIS fill-reducing ordering (about 7x faster factorization
// than AMD on PFV matrices). The symbolic analysis and the numeric factor are
// kept, so while the matrix is unchanged each solve is only the two
// triangular back-substitutions (cholmod_solve2 with reused workspace: no
// allocation after the first solve).
#pragma once
#include <cstdint>
#include <vector>

struct cholmod_common_struct;
struct cholmod_factor_struct;
struct cholmod_dense_struct;

namespace lab::pfv {

class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  // Analyses and factorizes the n x n SPD matrix given by triplets of its
  // lower triangle (row >= col; duplicates are summed). Throws
  // std::runtime_error if the matrix is not positive definite.
  //
  // `order`, when given (size n), is a fill-reducing elimination order to
  // use instead of METIS (order[k] = unknown eliminated k-th): the symbolic
  // analysis then costs a few ms instead of the nested dissection. When its
  // factor would have more than `max_nonzeros` entries (checked after the
  // symbolic analysis, before any numeric work), METIS orders instead;
  // used_given_order() tells which happened.
  void factorize(int n, const std::vector<int32_t>& row, const std::vector<int32_t>& col,
                 const std::vector<double>& value, const std::vector<int32_t>* order = nullptr,
                 double max_nonzeros = 0);
  bool used_given_order() const { return used_given_order_; }
  // The elimination order of the current factor (order[k] = unknown k-th).
  std::vector<int32_t> elimination_order() const;
  // x = A^-1 b with the current factor (x may alias nothing; b.size() == n).
  void solve(const std::vector<double>& b, std::vector<double>& x);

  int size() const { return n_; }
  bool factorized() const { return factor_ != nullptr; }
  double factor_nonzeros() const;  // entries of L
  int64_t factorizations() const { return factorizations_; }
  int64_t solves() const { return solves_; }
  double analyze_seconds() const { return analyze_seconds_; }  // last symbolic analysis (ordering)
  double numeric_seconds() const { return numeric_seconds_; }  // last numeric factorization

 private:
  void release();
  cholmod_common_struct* common_ = nullptr;
  cholmod_factor_struct* factor_ = nullptr;
  cholmod_dense_struct *b_ = nullptr, *x_ = nullptr, *y_ = nullptr, *e_ = nullptr;
  int n_ = 0;
  int64_t factorizations_ = 0, solves_ = 0;
  double analyze_seconds_ = 0, numeric_seconds_ = 0;
  bool used_given_order_ = false;
};

// Elimination tree of the symmetric matrix with the lower-triangle pattern
// (row, col) (the triplets of factorize; diagonal entries ignored) when
// unknown u is eliminated at rank pos[u]: the parent rank of each rank
// (the first later rank in its column of L), -1 for a root.
std::vector<int32_t> elimination_tree(int32_t n, const std::vector<int32_t>& row, const std::vector<int32_t>& col,
                                      const std::vector<int32_t>& pos);

}  // namespace lab::pfv
