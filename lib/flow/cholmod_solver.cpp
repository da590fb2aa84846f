#include "flow/cholmod_solver.hpp"

#include <cholmod.h>

#include <dlfcn.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>

namespace lab::pfv {

namespace {
double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// CHOLMOD 3 (SuiteSparse 5.12, Debian 12) opens OpenMP teams of a compiled-in
// CHOLMOD_OMP_NUM_THREADS = 4 threads inside the supernodal factorization,
// whatever omp_set_num_threads says. On two cores the four threads mostly
// yield to one another: the numeric factorization of the 10,000-sphere
// benchmark mesh took 0.42 s that way against 0.165 s with every CHOLMOD
// region run by the calling thread alone (also at --threads 2). While this
// guard lives, no parallel region is active, so CHOLMOD runs serially.
class SerialOpenMP {
 public:
  SerialOpenMP() : levels_(omp_get_max_active_levels()) { omp_set_max_active_levels(0); }
  ~SerialOpenMP() { omp_set_max_active_levels(levels_); }
  SerialOpenMP(const SerialOpenMP&) = delete;
  SerialOpenMP& operator=(const SerialOpenMP&) = delete;

 private:
  int levels_;
};
}  // namespace

SparseCholesky::SparseCholesky() {
  // The supernodal kernels call BLAS on small dense blocks: OpenBLAS threads
  // would only spin against the DEM's OpenMP threads. One BLAS thread (looked
  // up at run time: no link dependency on a particular BLAS).
  using SetThreads = void (*)(int);
  if (auto* set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(1);
  common_ = new cholmod_common;
  cholmod_start(common_);
  common_->print = 0;
  common_->error_handler = nullptr;
  // METIS nested dissection only (no AMD trial), supernodal factor.
  common_->nmethods = 1;
  common_->method[0].ordering = CHOLMOD_METIS;
  common_->postorder = 1;
  common_->supernodal = CHOLMOD_SUPERNODAL;
}

SparseCholesky::~SparseCholesky() {
  release();
  cholmod_finish(common_);
  delete common_;
}

void SparseCholesky::release() {
  if (factor_) cholmod_free_factor(&factor_, common_);
  if (b_) cholmod_free_dense(&b_, common_);
  if (x_) cholmod_free_dense(&x_, common_);
  if (y_) cholmod_free_dense(&y_, common_);
  if (e_) cholmod_free_dense(&e_, common_);
  n_ = 0;
}

void SparseCholesky::factorize(int n, const std::vector<int32_t>& row, const std::vector<int32_t>& col,
                               const std::vector<double>& value, const std::vector<int32_t>* order,
                               double max_nonzeros) {
  release();
  if (n <= 0) return;
  const SerialOpenMP serial;
  const size_t nz = value.size();
  cholmod_triplet* t = cholmod_allocate_triplet(n, n, nz, -1 /* lower */, CHOLMOD_REAL, common_);
  if (!t) throw std::runtime_error("CHOLMOD: out of memory");
  std::memcpy(t->i, row.data(), nz * sizeof(int32_t));
  std::memcpy(t->j, col.data(), nz * sizeof(int32_t));
  std::memcpy(t->x, value.data(), nz * sizeof(double));
  t->nnz = nz;
  cholmod_sparse* a = cholmod_triplet_to_sparse(t, nz, common_);
  cholmod_free_triplet(&t, common_);
  if (!a) throw std::runtime_error("CHOLMOD: cannot build the sparse matrix");
  const double t0 = now();
  used_given_order_ = false;
  if (order && static_cast<int>(order->size()) == n) {
    common_->method[0].ordering = CHOLMOD_GIVEN;
    std::vector<int32_t> perm(*order);
    factor_ = cholmod_analyze_p(a, perm.data(), nullptr, 0, common_);
    common_->method[0].ordering = CHOLMOD_METIS;
    used_given_order_ = factor_ != nullptr;
    if (factor_ && max_nonzeros > 0 && factor_nonzeros() > max_nonzeros) {
      cholmod_free_factor(&factor_, common_);
      used_given_order_ = false;
    }
  }
  if (!factor_) factor_ = cholmod_analyze(a, common_);
  const double t1 = now();
  if (!factor_) {
    cholmod_free_sparse(&a, common_);
    throw std::runtime_error("CHOLMOD: analysis failed");
  }
  cholmod_factorize(a, factor_, common_);
  analyze_seconds_ = t1 - t0;
  numeric_seconds_ = now() - t1;
  cholmod_free_sparse(&a, common_);
  if (common_->status != CHOLMOD_OK || factor_->minor < static_cast<size_t>(n)) {
    release();
    throw std::runtime_error("CHOLMOD: pressure matrix is not positive definite");
  }
  n_ = n;
  b_ = cholmod_allocate_dense(n, 1, n, CHOLMOD_REAL, common_);
  ++factorizations_;
}

void SparseCholesky::solve(const std::vector<double>& b, std::vector<double>& x) {
  if (!factor_) throw std::logic_error("SparseCholesky::solve before factorize");
  const SerialOpenMP serial;
  std::memcpy(b_->x, b.data(), static_cast<size_t>(n_) * sizeof(double));
  if (!cholmod_solve2(CHOLMOD_A, factor_, b_, nullptr, &x_, nullptr, &y_, &e_, common_))
    throw std::runtime_error("CHOLMOD: solve failed");
  x.resize(static_cast<size_t>(n_));
  std::memcpy(x.data(), x_->x, static_cast<size_t>(n_) * sizeof(double));
  ++solves_;
}

std::vector<int32_t> SparseCholesky::elimination_order() const {
  if (!factor_) return {};
  const auto* p = static_cast<const int*>(factor_->Perm);
  return std::vector<int32_t>(p, p + n_);
}

double SparseCholesky::factor_nonzeros() const {
  if (!factor_) return 0;
  if (factor_->is_super) {
    // Supernodal: sum over supernodes of (columns x rows) lower-trapezoid entries.
    double nnz = 0;
    const auto* super = static_cast<const int*>(factor_->super);
    const auto* pi = static_cast<const int*>(factor_->pi);
    for (size_t s = 0; s < factor_->nsuper; ++s) {
      const double nc = super[s + 1] - super[s], nr = pi[s + 1] - pi[s];
      nnz += nc * nr - nc * (nc - 1) / 2;
    }
    return nnz;
  }
  return static_cast<double>(static_cast<const int*>(factor_->p)[n_]);
}

// Liu's algorithm with path compression, as CSparse's cs_etree.
std::vector<int32_t> elimination_tree(int32_t n, const std::vector<int32_t>& row, const std::vector<int32_t>& col,
                                      const std::vector<int32_t>& pos) {
  std::vector<int32_t> start(static_cast<size_t>(n) + 1, 0);
  for (size_t e = 0; e < row.size(); ++e)
    if (row[e] != col[e]) ++start[std::max(pos[row[e]], pos[col[e]]) + 1];
  for (int32_t k = 0; k < n; ++k) start[k + 1] += start[k];
  std::vector<int32_t> below(start[n]), fill(start.begin(), start.end() - 1);
  for (size_t e = 0; e < row.size(); ++e)
    if (row[e] != col[e]) {
      const int32_t a = pos[row[e]], b = pos[col[e]];
      below[fill[std::max(a, b)]++] = std::min(a, b);
    }
  std::vector<int32_t> parent(n, -1), ancestor(n, -1);
  for (int32_t k = 0; k < n; ++k)
    for (int32_t q = start[k]; q < start[k + 1]; ++q)
      for (int32_t i = below[q], next; i != -1 && i < k; i = next) {
        next = ancestor[i];
        ancestor[i] = k;
        if (next == -1) parent[i] = k;
      }
  return parent;
}

}  // namespace lab::pfv
