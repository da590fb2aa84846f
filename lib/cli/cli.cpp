#include "cli/cli.hpp"

#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/error.hpp"
#include "core/version.hpp"
#include "dem/measures.hpp"
#include "io/state_io.hpp"

namespace lab::cli {

void add_common(CLI::App& app, Common& c, Kind kind, bool seeded) {
  app.add_option("-o,--out", c.out, "output HDF5 file (written atomically)")->required();
  app.add_option("--threads", c.threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", c.quiet, "no progress line on stderr");
  app.set_version_flag("--version", std::string(kVersion));
  if (seeded) {
    app.add_option_function<uint64_t>("--seed", [&c](const uint64_t& s) { c.seed = s; },
                                      "random seed (runs are deterministic for a seed and thread count)");
  }
  if (kind == Kind::Dynamic) {
    app.add_option("--max-steps", c.max_steps,
                   "stop after K DEM steps of this run (resumes included); the output records "
                   "target_reached")->check(CLI::NonNegativeNumber);
    app.add_option("--checkpoint-every", c.checkpoint_every, "write OUT.ckpt.h5 every K steps")
        ->check(CLI::NonNegativeNumber);
    app.add_flag("--resume", c.resume, "continue from OUT.ckpt.h5 when it exists (same command)");
  }
}

int thread_count() { return omp_get_max_threads(); }

int run_tool(CLI::App& app, Common& c, int argc, char** argv, const std::function<int()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    std::cerr << "error: " << msg << " (see " << app.get_name() << " --help)\n";
    return kExitUsage;
  }
  if (c.threads > 0) omp_set_num_threads(c.threads);
  try {
    return body();
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitInput;
  }
}

namespace {

std::string quote(const std::string& a) {
  if (!a.empty() && a.find_first_of(" \t\n'\"\\$`*?;&|<>()") == std::string::npos) return a;
  std::string q = "'";
  for (char ch : a) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

}  // namespace

std::string command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + quote(argv[i]);
  return s;
}

std::string fingerprint(int argc, char** argv) {
  static const char* with_value[] = {"--max-steps", "--threads", "--checkpoint-every"};
  static const char* flags[] = {"--resume", "--quiet"};
  std::string s;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    bool skip = false;
    for (const char* f : flags) skip = skip || a == f;
    for (const char* f : with_value) {
      if (a == f) { skip = true; ++i; }
      else if (a.rfind(std::string(f) + "=", 0) == 0) skip = true;
    }
    if (!skip) s += quote(a) + " ";
  }
  return s;
}

std::string checkpoint_path(const std::string& out) {
  const std::string ext = ".h5";
  if (out.size() > ext.size() && out.compare(out.size() - ext.size(), ext.size(), ext) == 0)
    return out.substr(0, out.size() - ext.size()) + ".ckpt.h5";
  return out + ".ckpt.h5";
}

RunOptions run_options(const Common& c, const std::string& tool, const std::string& fp,
                       const std::function<void(const std::string&, const State&)>& write) {
  RunOptions o;
  o.max_steps = c.max_steps;
  o.checkpoint_every = c.checkpoint_every;
  const std::string ckpt = checkpoint_path(c.out);
  o.checkpoint = [ckpt, fp, write](const State& s) {
    State copy = s;
    copy.run_text["checkpoint_of"] = fp;
    write(ckpt, copy);
  };
  if (!c.quiet) {
    // A terminal gets one line rewritten twice a second; a log file (make,
    // srun, nohup) a new line every 30 s, so that short runs leave none.
    const bool tty = isatty(STDERR_FILENO);
    const double period = tty ? 0.5 : 30.0;
    auto start = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    auto last = std::make_shared<double>(tty ? -1.0 : 0.0);
    o.progress = [tool, start, last, tty, period](const State& s, double funb, double fraction) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - *start).count();
      if (elapsed - *last < period) return;
      *last = elapsed;
      const auto sig = wall_stress(s.walls);
      char eta[32] = "?";
      if (fraction > 0) std::snprintf(eta, sizeof eta, "%.0fs", elapsed * (1.0 - fraction) / fraction);
      std::fprintf(stderr, "%s%s: step %lld  t %.4g s  F_unb %.2e  stress (%.4g, %.4g, %.4g) kPa  ETA %s%s",
                   tty ? "\r" : "", tool.c_str(), static_cast<long long>(s.step), s.time, funb, sig[0] / 1e3,
                   sig[4] / 1e3, sig[8] / 1e3, eta, tty ? "   " : "\n");
      std::fflush(stderr);
    };
  }
  return o;
}

bool load_checkpoint(const Common& c, const std::string& fp, State& state) {
  if (!c.resume) return false;
  const std::string ckpt = checkpoint_path(c.out);
  if (access(ckpt.c_str(), F_OK) != 0) return false;
  State s = read_state(ckpt);
  auto it = s.run_text.find("checkpoint_of");
  if (it == s.run_text.end() || it->second != fp)
    throw InputError(ckpt + ": checkpoint written by a different command; delete it or drop --resume");
  s.run_text.erase("checkpoint_of");
  state = std::move(s);
  return true;
}

State start_state(const Common& c, const std::string& fp, const std::string& input) {
  State s;
  if (load_checkpoint(c, fp, s)) return s;
  s = read_state(input);
  s.run_values.clear();
  s.run_text.clear();
  s.history = History{};
  return s;
}

std::vector<double> parse_list(const std::string& text, const std::string& flag) {
  std::vector<double> v;
  std::string t = text;
  for (char& ch : t) if (ch == ',') ch = ' ';
  std::istringstream in(t);
  std::string tok;
  while (in >> tok) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(x))
      throw InputError(flag + ": '" + tok + "' is not a number");
    v.push_back(x);
  }
  return v;
}

}  // namespace lab::cli

namespace lab::cli {

void finish_dynamic(const Common& c, const RunOptions& options, const State& state, bool target_reached,
                    const std::function<void(const std::string&, const State&)>& write) {
  if (options.progress && isatty(STDERR_FILENO)) std::fputc('\n', stderr);
  write(c.out, state);
  if (target_reached) std::remove(checkpoint_path(c.out).c_str());
  else options.checkpoint(state);
}

}  // namespace lab::cli
