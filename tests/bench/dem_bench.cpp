// dem-bench: cost of one DEM step per particle (tests/bench/bench.mk, `make bench`).
//
// Loads a state file, fixes all six walls (so an external code such as YADE can
// run exactly the same problem), then for 1 thread and for all processors:
// takes a fresh copy of the loaded state, builds the engine, warms up, and
// times K steps with std::chrono::steady_clock. Reports microseconds per
// particle-step, the speed-up, contacts per particle (2 C / N, particle-particle
// only), the pair-list rebuilds and refilters during the timed steps. The table goes to
// stdout and, with --out, to a file that tests/bench/yade_bench.py reads.
#include <omp.h>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/version.hpp"
#include "dem/engine.hpp"
#include "io/state_file.hpp"
#include "state/state.hpp"

#ifndef LAB_BENCH_BUILD
#define LAB_BENCH_BUILD "unknown"
#endif

namespace {

struct Result {
  int threads = 0;
  bool adaptive = false;  // the tools' default: each step's count chosen by measurement, up to `threads`
  int chosen = 0;         // adaptive: the count the governor had chosen at the end
  int64_t trials = 0, changes = 0;
  double seconds = 0.0;
  double us_per_particle_step = 0.0;
  double contacts_per_particle = 0.0;
  double pairs_per_particle = 0.0;  // listed pairs (touching or within the skin)
  double wall_contacts = 0.0;
  int64_t rebuilds = 0, filters = 0;
  std::vector<lab::Vec3> final_position;
};

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(colon + 2);
    }
  return "unknown";
}

Result run(const lab::State& loaded, int threads, bool adaptive, int64_t warmup, int64_t steps) {
  omp_set_num_threads(threads);
  lab::State s = loaded;  // fresh copy: every thread count starts from the same state
  lab::Engine e(s);
  e.adapt_threads(adaptive);
  e.run(warmup);
  const int64_t rebuilds0 = e.rebuild_count(), filters0 = e.filter_count();
  const auto t0 = std::chrono::steady_clock::now();
  e.run(steps);
  const auto t1 = std::chrono::steady_clock::now();
  Result r;
  r.threads = threads;
  r.adaptive = adaptive;
  r.chosen = e.thread_governor().chosen();
  r.trials = e.thread_governor().trials();
  r.changes = e.thread_governor().changes();
  r.seconds = std::chrono::duration<double>(t1 - t0).count();
  const double n = static_cast<double>(s.particles.size());
  r.us_per_particle_step = 1e6 * r.seconds / (n * static_cast<double>(steps));
  r.contacts_per_particle = 2.0 * static_cast<double>(e.contact_count()) / n;
  r.wall_contacts = static_cast<double>(e.wall_contact_count());
  r.pairs_per_particle = 2.0 * static_cast<double>(e.pairs().size()) / n;
  r.rebuilds = e.rebuild_count() - rebuilds0;
  r.filters = e.filter_count() - filters0;
  r.final_position = s.particles.position;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dem-bench: DEM cost per particle-step at 1 thread and at all processors (walls fixed)",
               "dem-bench"};
  std::string input, out;
  int64_t steps = 2000, warmup = 500;
  int max_threads = 0, repeat = 5;
  app.add_option("input", input, "state file (e.g. out/bench/packing-10k.h5)")->required()->check(CLI::ExistingFile);
  app.add_option("--steps", steps, "timed steps K")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--warmup", warmup, "untimed steps before timing")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--threads", max_threads, "second thread count (default: omp_get_num_procs())")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--repeat", repeat, "timed runs per thread count, alternating; the fastest is reported "
                 "(a shared or virtual machine adds noise, never speed)")->check(CLI::PositiveNumber)
      ->capture_default_str();
  double timeline = 0;
  app.add_option("--timeline", timeline,
                 "instead of the table: for this many seconds, blocks of 500 steps alternating 1 and all threads "
                 "(fixed), one line per block (s since start, threads, us per step): how the machine's two-thread "
                 "speed changes in time")->check(CLI::NonNegativeNumber);
  app.add_option("-o,--out", out, "also write the table to this file");
  CLI11_PARSE(app, argc, argv);

  try {
    lab::State loaded = lab::read_state(input);
    for (int w = 0; w < lab::Walls::count; ++w) loaded.walls.mode[w] = lab::WallMode::Fixed;
    const size_t n = loaded.particles.size();
    if (n == 0) throw lab::InputError(input + ": no particles");

    if (timeline > 0) {
      const int all = max_threads > 0 ? max_threads : omp_get_num_procs();
      lab::State s = loaded;
      lab::Engine e(s);
      e.adapt_threads(false);
      e.run(warmup);
      const auto start = std::chrono::steady_clock::now();
      auto since = [](std::chrono::steady_clock::time_point a) {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
      };
      for (int64_t b = 0; since(start) < timeline; ++b) {
        const int threads = b % 2 ? 1 : all;
        omp_set_num_threads(threads);
        const auto t0 = std::chrono::steady_clock::now();
        const double at = std::chrono::duration<double>(t0 - start).count();
        e.run(500);
        std::printf("%8.2f  %2d  %8.1f\n", at, threads, 1e6 * since(t0) / 500);
      }
      return 0;
    }
    // 1 and `all` threads fixed, then `all` as the tools run by default (the
    // count of each step chosen by measurement, dem/thread_governor.hpp).
    struct Config {
      int threads;
      bool adaptive;
    };
    std::vector<Config> configs{{1, false}};
    const int all = max_threads > 0 ? max_threads : omp_get_num_procs();
    if (all > 1) configs.insert(configs.end(), {{all, false}, {all, true}});
    std::vector<Result> results(configs.size());
    for (int k = 0; k < repeat; ++k)
      for (size_t c = 0; c < configs.size(); ++c) {
        Result r = run(loaded, configs[c].threads, configs[c].adaptive, warmup, steps);
        if (k == 0 || r.seconds < results[c].seconds) results[c] = std::move(r);
      }

    double dt = 0.0;
    {
      lab::State probe = loaded;
      lab::Engine e(probe);
      dt = e.timestep();
    }
    bool identical = true;  // the engine promises thread-count independent results
    const auto& a = results.front().final_position;
    for (const Result& r : results)
      for (size_t p = 0; p < n; ++p)
        if (a[p].x != r.final_position[p].x || a[p].y != r.final_position[p].y || a[p].z != r.final_position[p].z)
          identical = false;

    std::ostringstream os;
    char buf[512];
    os << "# dem-bench " << lab::kVersion << " (BUILD=" << LAB_BENCH_BUILD << "), " << cpu_model() << ", "
       << omp_get_num_procs() << " processors\n";
    std::snprintf(buf, sizeof buf,
                  "# %s: N = %zu, dt = %.6g s, walls fixed, warm-up %lld, timed %lld steps, best of %d runs\n",
                  input.c_str(), n, dt, static_cast<long long>(warmup), static_cast<long long>(steps), repeat);
    os << buf;
    os << "# threads  us/particle-step  speed-up  contacts/particle  wall-contacts  rebuilds  seconds  listed-pairs/particle  refilters\n";
    for (const Result& r : results) {
      const std::string label = std::to_string(r.threads) + (r.adaptive ? "-auto" : "");
      std::snprintf(buf, sizeof buf, "%9s  %16.4f  %8.2f  %17.3f  %13.0f  %8lld  %7.3f  %21.3f  %9lld\n", label.c_str(),
                    r.us_per_particle_step, results.front().us_per_particle_step / r.us_per_particle_step,
                    r.contacts_per_particle, r.wall_contacts, static_cast<long long>(r.rebuilds), r.seconds,
                    r.pairs_per_particle, static_cast<long long>(r.filters));
      os << buf;
    }
    for (const Result& r : results)
      if (r.adaptive)
        os << "# " << r.threads << "-auto: the tools' default, each step's thread count chosen by measurement up to "
           << r.threads << " (dem/thread_governor.hpp); at the end " << r.chosen << ", after " << r.trials
           << " trials and " << r.changes << " changes\n";
    if (results.size() > 1)
      os << "# final positions of every row " << (identical ? "identical to" : "DIFFER from") << " 1 thread\n";
    std::cout << os.str() << std::flush;
    if (!out.empty()) {
      std::ofstream f(out);
      f << os.str();
      if (!f) throw lab::InputError(out + ": cannot write");
    }
    return identical ? 0 : 1;
  } catch (const std::exception& ex) {
    std::cerr << "error: " << ex.what() << "\n";
    return 1;
  }
}
