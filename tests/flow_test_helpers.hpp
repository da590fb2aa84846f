// The flow tests' shared packing (tests/test_flow_*.cpp).
#pragma once
#include <omp.h>

#include "dem/sample_prep.hpp"
#include "state/state.hpp"

namespace flowtest {

using namespace lab;

// A jammed frictionless packing of 400 spheres (r_max = 2 r_min), built once.
inline const State& packing() {
  static const State s = [] {
    SampleSpec spec;
    spec.count = 400;
    spec.radius_ratio = 2.0;
    spec.funb = 1e-2;
    spec.seed = 3;
    spec.material.friction_deg = 0.0;
    State st = make_cloud(spec);
    // One thread: a small sample gains nothing from two, and a loaded
    // machine makes spinning OpenMP threads slow (results do not depend on it).
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    prepare_sample(st, spec, RunOptions{});
    omp_set_num_threads(threads);
    // As cli::DynamicRun::start: the next tool starts without the previous results.
    st.run_values.clear();
    st.run_text.clear();
    st.history = History{};
    return st;
  }();
  return s;
}

}  // namespace flowtest
