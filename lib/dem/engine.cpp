#include "dem/engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <omp.h>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "dem/contact_law.hpp"
#include "dem/reduce.hpp"

namespace lab {

namespace {

// The skins follow the motion. After each rebuild (refilter) the skin of the
// next list is scaled by the steps the last one lasted, so that it would
// have lasted kListSteps (kFilterSteps) steps: the interval is the skin over
// the fastest particle's speed. The skin stays between a tenth of the
// smallest radius, where quasi-static runs rebuild every few hundred steps,
// and the smallest radius; the near skin between kNearSkin of the least skin
// and the skin. At its least the evaluated list holds few pairs that do not
// touch (2.9 per particle for 2.5 touching on the benchmark packing, 3.5 at
// 0.25 of the skin), and a refilter, a pass over the candidates, comes every
// ~20 steps of a quasi-static run. In a sample whose free fines fly across
// their pores (a gap-graded radius expansion), the least skins rebuilt every
// few steps and refiltered every step. Which pairs are listed does not change
// any result (a listed pair that does not touch adds -0).
constexpr double kSkinMin = 0.1, kSkinMax = 1.0;  // of r_min
constexpr double kNearSkin = 0.05;                // of the least skin
constexpr double kListSteps = 100, kFilterSteps = 5;

// The skin for the next list: skin * target / lasted within [lo, hi], at most
// doubled or halved at once.
inline double adapted_skin(double skin, int64_t lasted, double target, double lo, double hi) {
  const double scale = std::clamp(target / std::max<double>(1.0, double(lasted)), 0.5, 2.0);
  return std::clamp(skin * scale, lo, hi);
}

// Branch-free sign (the damping test is unpredictable, so a branch would miss half the time).
inline double sign(double x) { return static_cast<double>((x > 0) - (x < 0)); }

// Non-viscous damping of eq. 2.27, component-wise: the force is reduced by
// lambda_d when it accelerates the particle and increased when it brakes it.
// The velocity tested is the mid-step estimate v(t - dt/2) + a dt/2.
inline double damped_kick(double v, double f, double inv_m, double lambda, double dt) {
  double a = f * inv_m;
  a *= 1.0 - lambda * sign(f * (v + 0.5 * dt * a));
  return v + a * dt;
}

}  // namespace

double stable_timestep(const Material& m, const std::vector<double>& radius) {
  if (radius.empty()) return 0.0;
  const double rmin = *std::min_element(radius.begin(), radius.end());
  return m.timestep_safety * rmin * std::sqrt(m.density / m.young);  // eq. 2.26
}

double run_timestep(const State& s) {
  return s.timestep > 0.0 ? s.timestep : stable_timestep(s.material, s.particles.radius);
}

Engine::Engine(State& state) : s_(state) { reset(); }

void Engine::set_mass(size_t p, double mass, double r) {
  inv_mass_[p] = 1.0 / mass;
  inv_inertia_[p] = 1.0 / (0.4 * mass * r * r);  // J = 2/5 m R^2 (eq. 2.12)
}

void Engine::reset() {
  const Material& m = s_.material;
  const size_t n = s_.particles.size();
  if (n == 0) throw InputError("the state has no particles");
  // Material, box, radii and coincident centres (state/state.hpp).
  if (const StateProblem p = mechanical_problem(s_, false)) throw StateError(p.dataset + ": " + p.what);
  inv_mass_.resize(n);
  inv_inertia_.resize(n);
  double rmin = 0.0;
  for (size_t p = 0; p < n; ++p) {
    const double r = s_.particles.radius[p];
    const double mass = m.density * 4.0 / 3.0 * kPi * r * r * r;
    set_mass(p, mass, r);
    rmin = p == 0 ? r : std::min(rmin, r);
  }
  s_.timestep = run_timestep(s_);
  dt_ = s_.timestep;
  skin_ = min_skin_ = kSkinMin * rmin;
  near_skin_ = kNearSkin * skin_;

  old_pairs_ = PairList{};
  pairs_ = PairList{};
  candidates_ = PairList{};
  shear_.clear();
  pair_force_.clear();
  pair_arm_.clear();
  touching_.clear();
  rebuild();

  // Import the saved shear history of the pairs that still overlap.
  const Contacts& cs = s_.contacts;
  for (size_t k = 0; k < cs.size(); ++k) {
    const int32_t i = static_cast<int32_t>(cs.pair[k][0]), j = static_cast<int32_t>(cs.pair[k][1]);
    const auto begin = pairs_.j.begin() + pairs_.first[i], end = pairs_.j.begin() + pairs_.first[i + 1];
    const auto it = std::lower_bound(begin, end, j);
    if (it == end || *it != j) continue;  // not touching any more: history is void
    const size_t c = it - pairs_.j.begin();
    if (!pair_touches(norm2(s_.particles.position[j] - s_.particles.position[i]), s_.particles.radius[i],
                      s_.particles.radius[j]))
      continue;
    shear_.set(c, cs.shear_displacement[k]);
    touching_[c] = 1;
    ++touch_count_[i];
  }
  // Wall forces are a function of positions only: recompute them.
  wall_springs(0, static_cast<int32_t>(s_.particles.size()), nullptr);
  wall_totals();
}

void Engine::step() {
  const int cap = omp_get_max_threads();
  if (!adapt_threads_ || cap == 1 || static_cast<int64_t>(s_.particles.size()) < kParallelMin) return advance();
  omp_set_num_threads(governor_.begin_step(cap));
  struct RestoreCap {  // the caller's limit again, whatever happens in the step
    int cap;
    ~RestoreCap() { omp_set_num_threads(cap); }
  } restore{cap};
  advance();
  governor_.end_step();
}

void Engine::advance() {
  if (time_phases_) return timed_step();
  integrate();
  move_walls();
  update_lists();
  compute_forces(dt_);
  s_.time += dt_;
  ++s_.step;
}

void Engine::update_lists() {
  if (needs_rebuild()) {
    const double rmin = *std::min_element(s_.particles.radius.begin(), s_.particles.radius.end());
    min_skin_ = kSkinMin * rmin;
    skin_ = adapted_skin(skin_, s_.step - rebuilt_at_, kListSteps, min_skin_, kSkinMax * rmin);
    near_skin_ = std::min(near_skin_, skin_);
    rebuild();
  } else if (needs_refilter()) {
    near_skin_ = adapted_skin(near_skin_, s_.step - filtered_at_, kFilterSteps, kNearSkin * min_skin_, skin_);
    refilter();
  }
}

void Engine::timed_step() {
  using clock = std::chrono::steady_clock;
  auto sec = [](clock::time_point a, clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  const auto t0 = clock::now();
  integrate();
  move_walls();
  const auto t1 = clock::now();
  update_lists();
  const auto t2 = clock::now();
  compute_forces(dt_);
  s_.time += dt_;
  ++s_.step;
  const auto t3 = clock::now();
  phase_.integrate += sec(t0, t1);
  phase_.neighbors += sec(t1, t2);
  phase_.forces += sec(t2, t3);
}

void Engine::integrate() {
  Particles& P = s_.particles;
  const int64_t n = static_cast<int64_t>(P.size());
  const double dt = dt_, lambda = s_.material.damping;
  // Flat views: each component is an independent scalar equation, which
  // lets the loops run in SIMD lanes (Vec3 is three contiguous doubles).
  double* x = flat(P.position.data());
  double* v = flat(P.velocity.data());
  double* w = flat(P.angular_velocity.data());
  double* f = flat(P.force.data());
  double* t = flat(P.torque.data());
  const double* inv_mass = inv_mass_.data();
  const double* inv_inertia = inv_inertia_.data();
  const Vec3* xp = P.position.data();
  const Vec3* x1 = x_at_filter_.data();
  // One pass in chunks of kChunk particles, so that what a chunk's kick and
  // drift wrote is still in L1 for its displacement test and its forces are
  // zeroed (compute_forces adds into zero) while their lines are held:
  // past the caches every array crosses from memory once per step.
  constexpr int64_t kChunk = 256;
  const int64_t chunks = (n + kChunk - 1) / kChunk;
  double max_f2 = max_fdisp2_;
#pragma omp parallel for schedule(static) reduction(max : max_f2) if (n >= kParallelMin)
  for (int64_t b = 0; b < chunks; ++b) {
    const int64_t p0 = b * kChunk, p1 = std::min(n, p0 + kChunk), k0 = 3 * p0, k1 = 3 * p1;
    // 1/m and 1/J repeated for the three components (a flat SIMD loop).
    alignas(64) double im[3 * kChunk], ii[3 * kChunk];
    for (int64_t p = p0; p < p1; ++p)
      for (int c = 0; c < 3; ++c) {
        im[3 * (p - p0) + c] = inv_mass[p];
        ii[3 * (p - p0) + c] = inv_inertia[p];
      }
#pragma omp simd
    for (int64_t k = k0; k < k1; ++k) {
      v[k] = damped_kick(v[k], f[k], im[k - k0], lambda, dt);  // eq. 2.13 + 2.27
      w[k] = damped_kick(w[k], t[k], ii[k - k0], lambda, dt);
      x[k] += v[k] * dt;                                          // eq. 2.14
      f[k] = 0.0;
      t[k] = 0.0;
    }
#pragma omp simd reduction(max : max_f2)
    for (int64_t p = p0; p < p1; ++p) max_f2 = std::max(max_f2, norm2(xp[p] - x1[p]));
  }
  max_fdisp2_ = max_f2;
}

void Engine::move_walls() {
  Walls& W = s_.walls;
  double areas[3];
  for (int ax = 0; ax < 3; ++ax) areas[ax] = W.area(ax);
  const double vmax = W.servo_max_speed;
  for (int w = 0; w < 6; ++w) {
    double inward = 0.0;  // displacement towards the sample this step, m
    switch (W.mode[w]) {
      case WallMode::Fixed: break;
      case WallMode::Velocity: inward = W.target[w] * dt_; break;
      case WallMode::Stress: {
        const double excess = W.force[w] - W.target[w] * areas[Walls::axis(w)];
        inward = W.stiffness[w] > 0 ? -W.servo_gain * excess / W.stiffness[w] : vmax * dt_;
        if (vmax > 0) inward = std::clamp(inward, -vmax * dt_, vmax * dt_);
        break;
      }
    }
    W.position[w] += Walls::is_max(w) ? -inward : inward;
  }
}

bool Engine::needs_rebuild() const {
  // A particle has moved from its build position by at most its drift up
  // to the last refresh plus its motion since.
  const double surface_motion = build_drift_ + std::sqrt(max_fdisp2_) + radius_growth_;
  double wall_motion = 0.0;
  for (int w = 0; w < 6; ++w) wall_motion = std::max(wall_motion, std::abs(s_.walls.position[w] - wall_at_build_[w]));
  // Two particle surfaces approach by at most 2 * surface_motion, a surface and
  // a wall by surface_motion + wall_motion: both must stay within the skin.
  return 2.0 * surface_motion >= skin_ || surface_motion + wall_motion >= skin_;
}

bool Engine::needs_refilter() const {
  return 2.0 * (std::sqrt(max_fdisp2_) + radius_growth_filter_) >= near_skin_;
}

void Engine::rebuild() {
  const Particles& P = s_.particles;
  const size_t n = P.size();
  double rmax = 0.0;
  for (double r : P.radius) rmax = std::max(rmax, r);
  Vec3 lo, hi;
  for (int ax = 0; ax < 3; ++ax) {
    lo[ax] = s_.walls.position[2 * ax] - rmax - skin_;
    hi[ax] = s_.walls.position[2 * ax + 1] + rmax + skin_;
  }
  build_pair_list(P.position, P.radius, skin_, lo, hi, candidates_);
  x_at_build_ = P.position;  // first: the refilter then measures no drift
  refilter();

  for (int w = 0; w < 6; ++w) {
    const int ax = Walls::axis(w);
    const double inward = Walls::is_max(w) ? -1.0 : 1.0;
    wall_candidates_[w].clear();
    for (size_t p = 0; p < n; ++p)
      if (inward * (P.position[p][ax] - s_.walls.position[w]) < P.radius[p] + skin_)
        wall_candidates_[w].push_back(static_cast<int32_t>(p));
    wall_spring_force_[w].resize(wall_candidates_[w].size());
    wall_spring_stiffness_[w].resize(wall_candidates_[w].size());
    wall_at_build_[w] = s_.walls.position[w];
  }
  radius_growth_ = 0.0;
  rebuilt_at_ = s_.step;
  ++rebuilds_;
}

// The evaluated pairs: candidates within near_skin_, with the shear history
// carried over from the previous list.
void Engine::refilter() {
  const Particles& P = s_.particles;
  const size_t n = P.size();
  std::swap(pairs_, old_pairs_);
  shear_.swap(old_shear_);
  std::swap(touching_, old_touching_);
  filter_pair_list(candidates_, P.position, P.radius, near_skin_, pairs_);
  const size_t np = pairs_.size();
  shear_.resize(np);
  touching_.resize(np);

  // Carry the shear history over: both lists are sorted by (i, j).
  const bool have_old = old_pairs_.first.size() == n + 1;
  touch_count_.resize(n);
#pragma omp parallel for schedule(dynamic, 256) if (int64_t(n) >= kParallelMin)
  for (int64_t i = 0; i < static_cast<int64_t>(n); ++i) {
    int32_t o = have_old ? old_pairs_.first[i] : 0;
    const int32_t oend = have_old ? old_pairs_.first[i + 1] : 0;
    int32_t touching = 0;
    for (int32_t c = pairs_.first[i]; c < pairs_.first[i + 1]; ++c) {
      while (o < oend && old_pairs_.j[o] < pairs_.j[c]) ++o;
      const bool kept = o < oend && old_pairs_.j[o] == pairs_.j[c];
      shear_.x[c] = kept ? old_shear_.x[o] : 0.0;
      shear_.y[c] = kept ? old_shear_.y[o] : 0.0;
      shear_.z[c] = kept ? old_shear_.z[o] : 0.0;
      touching_[c] = kept ? old_touching_[o] : 0;
      touching += touching_[c];
    }
    touch_count_[i] = touching;
  }
  // The drift since the rebuild is taken here, every few steps, so that the
  // integration tests every step against one reference only.
  x_at_filter_.resize(n);
  const Vec3* x = P.position.data();
  const Vec3* x0 = x_at_build_.data();
  Vec3* x1 = x_at_filter_.data();
  double drift2 = 0.0;
#pragma omp parallel for simd reduction(max : drift2) if (int64_t(n) >= kParallelMin)
  for (int64_t p = 0; p < static_cast<int64_t>(n); ++p) {
    drift2 = std::max(drift2, norm2(x[p] - x0[p]));
    x1[p] = x[p];
  }
  build_drift_ = std::sqrt(drift2);
  max_fdisp2_ = 0.0;
  radius_growth_filter_ = 0.0;
  filtered_at_ = s_.step;
  ++filters_;
}

namespace {

// Everything the contact law reads, gathered once per force evaluation.
struct ContactLaw {
  const Vec3 *x, *v, *w;
  const double* r;
  double *shx, *shy, *shz;  // shear history, component arrays
  int32_t* touching;  // not a char type: stores through it must not alias the doubles
  double young, kt_ratio, tan_phi, dt;

};

// The pair results: the total force on i and n x F, component arrays.
struct PairResults {
  double *fx, *fy, *fz;  // force on i
  double *ax, *ay, *az;  // n x F
};

// One pair c = (i, j) of evaluate_pairs(): one step of the contact law
// (dem/contact_law.hpp) updates its shear history and writes its results,
// zero history and zero results if it does not touch. A function of its own
// so that its Vec3 locals are not locals of the simd loop: GCC keeps those
// whose address is taken (by the operators) in per-lane arrays, and then
// does not vectorise the loop.
LAB_FORCE_INLINE void evaluate_pair(const ContactLaw& L, const PairResults& out, int64_t c, int64_t o, int32_t i,
                                    int32_t j) {
  const double* x = flat(L.x);
  const double* v = flat(L.v);
  const double* w = flat(L.w);
  // 32-bit indices: GCC then loads with hardware gathers (dword indices)
  // instead of element by element.
  const int32_t i3 = 3 * i, j3 = 3 * j;
  auto at = [](const double* a, int32_t k) { return Vec3{a[k], a[k + 1], a[k + 2]}; };
  const Vec3 d = at(x, j3) - at(x, i3);
  const double dist2 = norm2(d), ri = L.r[i], rj = L.r[j];
  const bool touches = pair_touches(dist2, ri, rj);
  const PairNormal g = pair_normal(d, dist2, ri, rj, L.young);
  const double kt = tangential_stiffness(L.kt_ratio, g.kn);
  Vec3 u{L.shx[c], L.shy[c], L.shz[c]};
  const Vec3 wi = at(w, i3), wj = at(w, j3);
  rotate_shear(u, g.n, wi + wj, L.dt);
  // Unconditional so that the loop has no masked loads; dt = 0 adds +-0.
  u += shear_velocity(g, at(v, i3), at(v, j3), wi, wj, ri, rj) * L.dt;  // eq. 2.20-2.21
  coulomb_cap(u, kt, g.fn, L.tan_phi);
  const PairForce f = pair_force(g, u, kt);
  L.shx[c] = touches ? u.x : 0.0;
  L.shy[c] = touches ? u.y : 0.0;
  L.shz[c] = touches ? u.z : 0.0;
  L.touching[c] = touches ? 1 : 0;
  // -0 for pairs that do not touch: x + (-0) = x exactly for every x, so
  // the sums can add every listed pair without a test (and F - (-0) = F for
  // the reaction on j).
  out.fx[o] = touches ? f.force.x : -0.0;
  out.fy[o] = touches ? f.force.y : -0.0;
  out.fz[o] = touches ? f.force.z : -0.0;
  out.ax[o] = touches ? f.arm.x : -0.0;
  out.ay[o] = touches ? f.arm.y : -0.0;
  out.az[o] = touches ? f.arm.z : -0.0;
}

// Pairs per block of the single-thread path and per prefetch chunk; the
// partners are prefetched two blocks ahead (measured: 2-5 % faster than one
// past the caches, no different from four).
constexpr int32_t kBlock = 256;

// Software prefetch (to L2) of what the pairs [c0, c1) read of their second
// members j: in Morton order most j are near their pair's i, whose lines the
// hardware prefetcher streams, but one pair in ten reaches more than 500
// particles away; at 250,000 to 1,000,000 spheres those misses cost a
// third of the step (tests/bench/README.md, "Engine changes kept").
inline void prefetch_partners(const ContactLaw& L, const int32_t* pj, int64_t c0, int64_t c1) {
  for (int64_t c = c0; c < c1; ++c) {
    const int32_t j = pj[c];
    __builtin_prefetch(L.x + j, 0, 2);
    __builtin_prefetch(L.v + j, 0, 2);
    __builtin_prefetch(L.w + j, 0, 2);
    __builtin_prefetch(L.r + j, 0, 2);
  }
}
// The same for the sums' reactions on j.
inline void prefetch_reactions(const Vec3* F, const Vec3* T, const int32_t* pj, int64_t c0, int64_t c1) {
  for (int64_t c = c0; c < c1; ++c) {
    __builtin_prefetch(F + pj[c], 1, 2);
    __builtin_prefetch(T + pj[c], 1, 2);
  }
}

// The contact law on the pairs [c0, c1), in SIMD lanes, the results of
// pair c at c - c0 (a block buffer). Inlined into each instantiation of
// the sweep: called from two, GCC no longer inlines it, and one thread is 5 %
// slower at 54,000 spheres.
LAB_FORCE_INLINE void evaluate_block(const ContactLaw& L, const int32_t* pi, const int32_t* pj, int64_t c0, int64_t c1,
                    const PairResults& out) {
  const ContactLaw law = L;
  const PairResults res = out;
#pragma omp simd
  for (int64_t c = c0; c < c1; ++c) evaluate_pair(law, res, c, c - c0, pi[c], pj[c]);
}

// The law and the sums of the particles [lo, hi), in blocks of about kBlock
// pairs (whole particles): the results of a block stay in L1 between the two
// instead of a round trip through the caches or memory (96 bytes per pair).
// With kHandover (several threads), reactions on j >= hi belong to the next
// range, and the pairs of a shared particle (one with partners below lo,
// whose sum must wait for the barrier) and those crossing hi are also written
// to `handover` for the sums after the barrier.
struct ForceSweep {
  ContactLaw law;
  const int32_t *first, *pi, *pj;
  Vec3 *F, *T;
  const double* r;
  const Vec3* ext;  // external forces, or nullptr
  PairResults handover;
  const uint8_t* shared;
  int64_t np;
};
template <bool kHandover, class Block>
void sweep_range(const ForceSweep& in, int32_t lo, int32_t hi, Block& block) {
  // Local copies of the pointers: the stores through F and T cannot reach
  // them, so they stay in registers (read through `in`, one thread is 4 %
  // slower at 54,000 spheres).
  const int32_t *const first = in.first, *const pi = in.pi, *const pj = in.pj;
  Vec3 *const F = in.F, *const T = in.T;
  const double* const r = in.r;
  const Vec3* const ext = in.ext;
  const uint8_t* const shared = in.shared;
  const PairResults handover = in.handover;
  const int64_t np = in.np;
  for (int32_t i = lo; i < hi;) {
    const int32_t i0 = i, c0 = first[i0];
    while (i < hi && first[i] - c0 < kBlock) ++i;
    const int32_t c1 = first[i];
    if (block.force.x.size() < size_t(c1 - c0)) {  // grows to the largest block once, then never again
      block.force.resize(c1 - c0);
      block.arm.resize(c1 - c0);
    }
    const PairResults b{block.force.x.data(), block.force.y.data(), block.force.z.data(),
                        block.arm.x.data(),   block.arm.y.data(),   block.arm.z.data()};
    const int64_t pf0 = std::min<int64_t>(np, c1 + kBlock), pf1 = std::min<int64_t>(np, c1 + 2 * kBlock);
    prefetch_partners(in.law, pj, pf0, pf1);
    prefetch_reactions(F, T, pj, pf0, pf1);
    evaluate_block(in.law, pi, pj, c0, c1, b);
    for (int32_t q = i0; q < i; ++q) {
      Vec3 fi = F[q], ti = T[q];
      for (int32_t c = first[q]; c < first[q + 1]; ++c) {
        const int32_t o = c - c0;
        const Vec3 fc{b.fx[o], b.fy[o], b.fz[o]}, ac{b.ax[o], b.ay[o], b.az[o]};
        fi += fc;
        ti += ac;
        const int32_t j = pj[c];
        if constexpr (kHandover) {
          if (j >= hi || shared[q] || shared[j]) {
            const PairResults& h = handover;
            h.fx[c] = fc.x, h.fy[c] = fc.y, h.fz[c] = fc.z;
            h.ax[c] = ac.x, h.ay[c] = ac.y, h.az[c] = ac.z;
          }
          if (j >= hi) continue;
        }
        F[j] -= fc;  // the reaction: the same bits as adding -F
        T[j] += ac;
      }
      if (ext) fi += ext[q];
      F[q] = fi;
      T[q] = ti * r[q];
    }
  }
}

}  // namespace

// One summation path for any thread count: each thread runs the contact law
// and the per-particle sums of its own particle range together, in blocks of
// about kBlock pairs whose results stay in L1. The sums add the same values
// in the same (serial) order as one thread over all particles, so the forces
// are the same bits for any thread count, and the count may change between
// steps (Determinism tests). It replaced two paths, the blocked sweep at one
// thread and two passes (the law over pair ranges, the sums over particle
// ranges, 96 bytes a pair through the caches) at several: the two passes
// scaled worse (tests/bench/README.md, "Engine changes kept").
void Engine::compute_forces(double shear_dt) {
  Particles& P = s_.particles;
  const Material& m = s_.material;
  const ContactLaw law{P.position.data(), P.velocity.data(), P.angular_velocity.data(), P.radius.data(),
                       shear_.x.data(), shear_.y.data(), shear_.z.data(), touching_.data(), m.young, m.stiffness_ratio,
                       std::tan(deg_to_rad(m.friction_deg)), shear_dt};
  const double* r = P.radius.data();
  const int32_t* first = pairs_.first.data();
  const int32_t* pj = pairs_.j.data();
  const Vec3* ext = external_force_ ? external_force_->data() : nullptr;
  Vec3* F = P.force.data();
  Vec3* T = P.torque.data();
  const int64_t n = static_cast<int64_t>(P.size());
  const int64_t np = static_cast<int64_t>(pairs_.size());

  // Each particle sums its contacts in increasing partner index: first the
  // reactions of the pairs where it is the second member (partners i < p),
  // then its own pairs (partners j > p). Threads own contiguous particle
  // ranges; a particle with partners in a lower range ("shared") is summed
  // again after the barrier from the pair results its partners' owners hand
  // over, in that order, so that every sum is the serial one.
  const int threads = np < kParallelMin ? 1 : std::max(1, omp_get_max_threads());
  const bool new_ranges =
      threads != range_threads_ || ranges_built_at_ != filters_ || (threads > 1 && shared_.size() != size_t(n));
  if (new_ranges) {
    // Particle ranges change only with the pair list; balanced by estimated
    // cost: a touching pair about five times a listed one that does not
    // touch, plus a constant per particle.
    range_threads_ = threads;
    ranges_built_at_ = filters_;
    range_start_.assign(threads + 1, static_cast<int32_t>(n));
    range_start_[0] = 0;
    const int32_t* touch_count = touch_count_.data();  // at the last refresh
    auto cost = [&](int32_t i) { return 2 + (first[i + 1] - first[i]) + 4 * touch_count[i]; };
    int64_t total = 0;
    for (int32_t i = 0; i < n; ++i) total += cost(i);
    int64_t acc = 0;
    int t = 1;
    for (int32_t i = 0; i < n && t < threads; ++i) {
      acc += cost(i);
      while (t < threads && acc >= total * t / threads) range_start_[t++] = i + 1;
    }
    incoming_.resize(threads);
    if (threads > 1) shared_.assign(n, 0);
  }
  const int32_t* pi = pairs_.i.data();
  const int32_t* aj_start = pairs_.as_j_start.data();
  const int32_t* aj = pairs_.as_j.data();
  if (threads > 1 && pair_force_.x.size() != size_t(np)) {  // the pairs a thread hands over
    pair_force_.resize(np);
    pair_arm_.resize(np);
  }
  if (blocks_.size() < size_t(threads)) blocks_.resize(threads);
  const PairResults res{pair_force_.x.data(), pair_force_.y.data(), pair_force_.z.data(),
                        pair_arm_.x.data(),   pair_arm_.y.data(),   pair_arm_.z.data()};
  const int32_t* bounds = range_start_.data();
  const ForceSweep sweep{law, first, pi, pj, F, T, r, ext, res, shared_.data(), np};

  if (threads == 1) {
    sweep_range<false>(sweep, 0, static_cast<int32_t>(n), blocks_[0]);
    wall_springs(0, static_cast<int32_t>(n), F);
  } else {
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
      const int32_t lo = bounds[t], hi = bounds[t + 1];
      // The shared particles of the range: those with partners below lo
      // (as_j lists ascend in i: the first entry tells). Which they are
      // changes with the ranges.
      std::vector<int32_t>& incoming = incoming_[t];
      if (new_ranges) {
        incoming.clear();
        for (int32_t p = lo; p < hi; ++p) {
          shared_[p] = lo > 0 && aj_start[p] < aj_start[p + 1] && pi[aj[aj_start[p]]] < lo;
          if (shared_[p]) incoming.push_back(p);
        }
      }
      sweep_range<true>(sweep, lo, hi, blocks_[t]);
#pragma omp barrier
      // A shared particle's sum anew, in the serial order: the reactions of
      // its partners i < p ascending, then its own pairs.
      for (const int32_t p : incoming) {
        Vec3 f{0.0, 0.0, 0.0}, tq{0.0, 0.0, 0.0};
        for (int32_t k = aj_start[p]; k < aj_start[p + 1]; ++k) {
          const int32_t c = aj[k];
          f -= Vec3{res.fx[c], res.fy[c], res.fz[c]};
          tq += Vec3{res.ax[c], res.ay[c], res.az[c]};
        }
        for (int32_t c = first[p]; c < first[p + 1]; ++c) {
          f += Vec3{res.fx[c], res.fy[c], res.fz[c]};
          tq += Vec3{res.ax[c], res.ay[c], res.az[c]};
        }
        if (ext) f += ext[p];
        F[p] = f;
        T[p] = tq * r[p];
      }
      wall_springs(lo, hi, F);
    }
  }
  wall_totals();
}

// Force on i and n x F of a touching pair, recomputed from the geometry and
// the stored shear displacement (the force loop's law, hence its bits).
Engine::PairOut Engine::pair_result(size_t c) const {
  const Particles& P = s_.particles;
  const int32_t i = pairs_.i[c], j = pairs_.j[c];
  const Vec3 d = P.position[j] - P.position[i];
  const PairNormal g = pair_normal(d, norm2(d), P.radius[i], P.radius[j], s_.material.young);
  const PairForce f = pair_force(g, shear_.get(c), tangential_stiffness(s_.material.stiffness_ratio, g.kn));
  return {f.force, f.arm};
}

// Frictionless walls: normal springs only. wall_springs() evaluates the
// candidates p in [lo, hi) (threads take their own particle ranges, after the
// contact sums: each particle adds its walls in wall order) and keeps each
// spring's force and stiffness, 0 when it does not touch; wall_totals() then
// sums them per wall in candidate order (adding 0 changes no bit), so the
// totals do not depend on the split.
void Engine::wall_springs(int32_t lo, int32_t hi, Vec3* force) {
  const double young = s_.material.young;
  const Vec3* x = s_.particles.position.data();
  const double* r = s_.particles.radius.data();
  for (int wi = 0; wi < 6; ++wi) {
    const int ax = Walls::axis(wi);
    const double inward = Walls::is_max(wi) ? -1.0 : 1.0;
    const double wall = s_.walls.position[wi];
    const std::vector<int32_t>& cand = wall_candidates_[wi];
    const size_t c0 = std::lower_bound(cand.begin(), cand.end(), lo) - cand.begin();
    const size_t c1 = std::lower_bound(cand.begin() + c0, cand.end(), hi) - cand.begin();
    double* fw = wall_spring_force_[wi].data();
    double* kw = wall_spring_stiffness_[wi].data();
    for (size_t c = c0; c < c1; ++c) {
      const int32_t p = cand[c];
      const double delta = wall_overlap(r[p], x[p][ax], wall, inward);
      const bool touches = delta > 0;
      const double k = touches ? wall_stiffness(young, r[p]) : 0.0;
      const double f = normal_force(k, delta);
      fw[c] = f;
      kw[c] = k;
      if (force && touches) force[p][ax] += inward * f;
    }
  }
}

void Engine::wall_totals() {
  wall_contacts_ = 0;
  wall_contact_force_sum_ = 0.0;
  for (int wi = 0; wi < 6; ++wi) {
    double fsum = 0.0, ksum = 0.0;
    int64_t touching = 0;
    const size_t nc = wall_candidates_[wi].size();
    const double* fw = wall_spring_force_[wi].data();
    const double* kw = wall_spring_stiffness_[wi].data();
    for (size_t c = 0; c < nc; ++c) {
      fsum += fw[c];
      ksum += kw[c];
      touching += kw[c] > 0;
    }
    s_.walls.force[wi] = fsum;
    s_.walls.stiffness[wi] = ksum;
    wall_contacts_ += touching;
    wall_contact_force_sum_ += fsum;
  }
}

void Engine::refresh_forces() {
  std::fill(s_.particles.force.begin(), s_.particles.force.end(), Vec3{});
  std::fill(s_.particles.torque.begin(), s_.particles.torque.end(), Vec3{});
  compute_forces(0.0);
}

void Engine::scale_radii(double factor) {
  Particles& P = s_.particles;
  const Material& m = s_.material;
  double rmax = 0.0;
  for (size_t p = 0; p < P.size(); ++p) {
    double& r = P.radius[p];
    r *= factor;
    rmax = std::max(rmax, r);
    const double mass = m.density * 4.0 / 3.0 * kPi * r * r * r;
    set_mass(p, mass, r);
  }
  if (factor > 1.0) {
    radius_growth_ += (factor - 1.0) / factor * rmax;
    radius_growth_filter_ += (factor - 1.0) / factor * rmax;
  }
}

void Engine::export_contacts() {
  Contacts& cs = s_.contacts;
  cs.clear();
  const double kt_ratio = s_.material.stiffness_ratio, young = s_.material.young;
  const auto& r = s_.particles.radius;
  for (size_t c = 0; c < pairs_.size(); ++c) {
    if (!touching_[c]) continue;
    const int32_t i = pairs_.i[c], j = pairs_.j[c];
    const double kt = pair_stiffness(kt_ratio * young, r[i], r[j]);  // k_t = alpha k_n: eq. 2.16 with alpha E
    const Vec3 ft = shear_.get(c) * kt;
    cs.pair.push_back({i, j});
    cs.shear_displacement.push_back(shear_.get(c));
    cs.shear_force.push_back(ft);
    cs.normal_force.push_back(pair_result(c).force - ft);
  }
}

double Engine::mean_contact_force() const {
  const double sum = pair_sum([&](size_t c) { return touching_[c] ? norm(pair_result(c).force) : 0.0; });
  const double count = static_cast<double>(contact_count() + wall_contacts_);
  return count > 0 ? (sum + wall_contact_force_sum_) / count : 0.0;
}

double Engine::unbalanced_force() const {
  const size_t n = s_.particles.size();
  if (n == 0) return 0.0;
  const double mean_contact = mean_contact_force();
  if (mean_contact <= 0.0) return 0.0;
  const Vec3* F = s_.particles.force.data();
  const double mean_resultant = deterministic_sum(n, [&](size_t p) { return norm(F[p]); }) / double(n);
  return mean_resultant / mean_contact;
}

double Engine::kinetic_energy() const {
  const Particles& P = s_.particles;
  return deterministic_sum(P.size(), [&](size_t p) {
    return 0.5 * norm2(P.velocity[p]) / inv_mass_[p] + 0.5 * norm2(P.angular_velocity[p]) / inv_inertia_[p];
  });
}

double Engine::kinetic_energy_in(const Vec3& lo, const Vec3& hi, int64_t& count) const {
  const Particles& P = s_.particles;
  auto inside = [&](size_t p) {
    const Vec3& x = P.position[p];
    return x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
  };
  count = 0;
  for (size_t p = 0; p < P.size(); ++p) count += inside(p);
  // zero terms outside: the same summation tree as kinetic_energy()
  return deterministic_sum(P.size(), [&](size_t p) {
    if (!inside(p)) return 0.0;
    return 0.5 * norm2(P.velocity[p]) / inv_mass_[p] + 0.5 * norm2(P.angular_velocity[p]) / inv_inertia_[p];
  });
}

double Engine::elastic_energy() const {
  const Particles& P = s_.particles;
  const double young = s_.material.young, kt_ratio = s_.material.stiffness_ratio;
  double e = pair_sum([&](size_t c) {
    const int32_t i = pairs_.i[c], j = pairs_.j[c];
    const double delta = P.radius[i] + P.radius[j] - norm(P.position[j] - P.position[i]);
    if (delta <= 0) return 0.0;
    const double kn = pair_stiffness(young, P.radius[i], P.radius[j]);
    return spring_energy(kn, delta) + 0.5 * kt_ratio * kn * norm2(shear_.get(c));
  });
  for (int w = 0; w < 6; ++w) {
    const int ax = Walls::axis(w);
    const double inward = Walls::is_max(w) ? -1.0 : 1.0;
    for (int32_t p : wall_candidates_[w]) {
      const double delta = wall_overlap(P.radius[p], P.position[p][ax], s_.walls.position[w], inward);
      if (delta > 0) e += spring_energy(wall_stiffness(young, P.radius[p]), delta);
    }
  }
  return e;
}

int64_t Engine::contact_count() const {
  const int64_t np = static_cast<int64_t>(pairs_.size());
  int64_t count = 0;
#pragma omp parallel for reduction(+ : count) if (np >= kParallelMin)
  for (int64_t c = 0; c < np; ++c) count += touching_[c];
  return count;
}

std::vector<int32_t> Engine::contacts_per_particle() const {
  const Particles& P = s_.particles;
  std::vector<int32_t> z(P.size(), 0);
  for (size_t c = 0; c < pairs_.size(); ++c)
    if (touching_[c]) {
      ++z[pairs_.i[c]];
      ++z[pairs_.j[c]];
    }
  for (int w = 0; w < 6; ++w) {
    const int ax = Walls::axis(w);
    const double inward = Walls::is_max(w) ? -1.0 : 1.0;
    for (int32_t p : wall_candidates_[w])
      if (wall_overlap(P.radius[p], P.position[p][ax], s_.walls.position[w], inward) > 0) ++z[p];
  }
  return z;
}

int64_t Engine::rattler_count() const {
  const auto z = contacts_per_particle();
  return std::count(z.begin(), z.end(), 0);
}

}  // namespace lab
