#include "cli/cli.hpp"

#include <omp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/version.hpp"
#include "dem/measures.hpp"
#include "io/files.hpp"
#include "io/h5.hpp"
#include "io/sha256.hpp"
#include "io/state_file.hpp"
#include "io/xdmf.hpp"
#include "state/progress.hpp"

namespace lab::cli {

namespace {

std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The whole text as a number in strtod's syntax ("nan" and "inf" included);
// false for anything else ("1x", "").
bool parse_number(const std::string& text, double& x) {
  if (text.empty()) return false;
  char* end = nullptr;
  x = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

// A validator on the parsed number; `bad` returns the complaint or "".
CLI::Validator numeric(const std::string& desc, std::function<std::string(double)> bad) {
  return CLI::Validator(
      [bad](std::string& text) -> std::string {
        double x;
        if (text.empty()) return "an empty value is not a number";
        if (!parse_number(text, x)) return text + " is not a number";
        if (!std::isfinite(x)) return text + " is not a finite number";
        return bad(x);
      },
      desc);
}

}  // namespace

CLI::Validator positive() {
  return numeric("> 0", [](double x) { return x > 0 ? std::string() : g(x) + " is not > 0"; });
}

CLI::Validator at_least(double lo) {
  return numeric(">= " + g(lo), [lo](double x) { return x >= lo ? std::string() : g(x) + " is not >= " + g(lo); });
}

CLI::Validator non_negative() { return at_least(0); }

CLI::Validator range(double lo, double hi) {
  const std::string bounds = "[" + g(lo) + ", " + g(hi) + "]";
  return numeric("in " + bounds, [lo, hi, bounds](double x) {
    return x >= lo && x <= hi ? std::string() : g(x) + " is not in " + bounds;
  });
}

CLI::Validator existing_file() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        struct stat st;
        if (::stat(path.c_str(), &st) != 0)
          return errno == ENOENT ? "File does not exist: " + path : path + ": " + std::strerror(errno);
        if (S_ISDIR(st.st_mode)) return path + " is a directory, not a file";
        if (!S_ISREG(st.st_mode)) return path + " is not a regular file (" + non_regular_kind(path) + ")";
        return "";
      },
      "FILE");
}

CLI::Validator size(double bytes_each, const char* unit) {
  return numeric("> 0", [bytes_each, unit](double x) {
    if (!(x > 0)) return g(x) + " is not > 0";
    char text[32];
    std::snprintf(text, sizeof text, x == std::floor(x) && x < 1e18 ? "%.0f" : "%g", x);
    return memory_shortfall(text, x, bytes_each, unit);
  });
}

namespace {

// The text of an integer flag: decimal digits with an optional sign, within
// int64 (uint64 for an unsigned one). CLI11 alone reads "010" as octal 8,
// "0x10" as 16, and clamps 9223372036854775808 to 2^63 - 1.
CLI::Validator integer_text(bool is_unsigned) {
  return CLI::Validator(
      [is_unsigned](std::string& text) -> std::string {
        if (text.empty()) return "an empty value is not an integer";
        const size_t digits = text[0] == '+' || text[0] == '-' ? 1 : 0;
        if (digits == text.size() || text.find_first_not_of("0123456789", digits) != std::string::npos)
          return text + " is not an integer (decimal digits expected)";
        if (text.size() > digits + 1 && text[digits] == '0')
          return text + " has a leading zero (decimal integers only; 010 would be read as octal 8)";
        errno = 0;
        if (is_unsigned) {
          if (text[0] == '-') return text + " is negative";
          (void)std::strtoull(text.c_str(), nullptr, 10);
          if (errno == ERANGE) return text + " does not fit in a 64-bit unsigned integer";
        } else {
          (void)std::strtoll(text.c_str(), nullptr, 10);
          if (errno == ERANGE) return text + " does not fit in a 64-bit integer";
        }
        return std::string();
      },
      "");
}

// Every numeric option refuses an empty value and, if integral, any text
// but a decimal integer in range, whatever validators the tool gave it.
void check_numeric_text(CLI::App& app) {
  for (CLI::Option* opt : app.get_options()) {
    if (!opt->nonpositional() || opt->get_expected_max() == 0) continue;
    const std::string type = opt->get_type_name();
    const std::string base = type.substr(0, type.find_first_of(": "));
    if (base == "INT" || base == "UINT") opt->check(integer_text(base == "UINT"));
    else if (base == "FLOAT")
      opt->check(CLI::Validator(
          [](std::string& text) { return text.empty() ? std::string("an empty value is not a number") : std::string(); },
          ""));
  }
}

}  // namespace

void add_common(CLI::App& app, Common& c, bool seeded) {
  app.add_option("-o,--out", c.out, "output HDF5 file (written atomically)")->required();
  app.add_option("--threads", c.threads, "OpenMP threads at most (default: OMP_NUM_THREADS or all cores); DEM steps use as many of them as their timing finds fastest (the results do not depend on it)")
      ->check(range(0, 4096));
  app.add_flag("--quiet", c.quiet, "no progress line on stderr");
  app.set_version_flag("--version", std::string(kVersion));
  if (seeded) {
    // Parsed by hand: CLI11 wraps "-1" around to 2^64 - 1 for an unsigned type.
    app.add_option_function<std::string>(
           "--seed",
           [&c](const std::string& text) {
             errno = 0;
             char* end = nullptr;
             const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
             if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || errno == ERANGE)
               throw CLI::ValidationError("--seed", text + " is not an integer in [0, 2^64 - 1]");
             c.seed = v;
           },
           "random seed, an integer in [0, 2^64 - 1] (runs are deterministic for a seed and thread count)")
        ->type_name("UINT");
  }
  if (c.kind == Kind::Dynamic) {
    app.add_option("--max-steps", c.max_steps,
                   "stop after K DEM steps of this run (resumes included; 0: no limit); the output records "
                   "target_reached and a checkpoint is left for --resume")->check(non_negative());
    app.add_option("--checkpoint-every", c.checkpoint_every, "write OUT.ckpt.h5 every K steps (0: never)")
        ->check(non_negative());
    app.add_flag("--resume", c.resume,
                 "continue from OUT.ckpt.h5 when it was written by the same command on the same input files; "
                 "otherwise start anew and replace it");
  }
}

void add_renamed(CLI::App& app, const std::string& old_flag, const std::string& new_flag, const std::string& why) {
  const std::string message = "renamed " + new_flag + " (" + why + ")";
  app.add_option(old_flag, [old_flag, message](const CLI::results_t&) -> bool {
       throw CLI::ValidationError(old_flag, message);
     })
      ->expected(0, 1)
      ->group("");
}

int thread_count() { return omp_get_max_threads(); }

Provenance Common::provenance(std::vector<std::string> inputs, std::optional<int64_t> seed) const {
  return Provenance{name(), command_line(argc, argv), std::move(inputs), thread_count(), seed};
}

namespace {

// Checks that hold for every tool, after parsing: no flag value is a
// non-finite number (a validator-free flag would otherwise take "nan"), and
// the output has a name.
void check_parsed(const CLI::App& app, const Common& c) {
  for (const CLI::Option* opt : app.get_options()) {
    if (!opt->nonpositional()) continue;
    for (const std::string& text : opt->results()) {
      double x;
      if (parse_number(text, x) && !std::isfinite(x))
        throw UsageError(opt->get_name() + ": " + text + " is not a finite number");
    }
  }
  if (c.out.empty()) throw UsageError("--out: empty file name");
}

}  // namespace

int run_tool(CLI::App& app, Common& c, int argc, char** argv, const std::function<int()>& body) {
  c.argc = argc;
  c.argv = argv;
  check_numeric_text(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ConversionError& e) {
    // CLI11's "Could not convert: --bins = 99999999999": a value outside the
    // flag's type (an int flag given more than 2^31 - 1).
    std::string msg = e.what();
    const std::string head = "Could not convert: ";
    if (msg.rfind(head, 0) == 0 && msg.find(" = ") != std::string::npos) {
      const size_t eq = msg.find(" = ");
      msg = msg.substr(head.size(), eq - head.size()) + ": " + msg.substr(eq + 3) +
            " is not a value of this flag's type (out of its range?)";
    }
    std::cerr << "error: " << msg << " (see " << app.get_name() << " --help)\n";
    return kExitUsage;
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    std::cerr << "error: " << msg << " (see " << app.get_name() << " --help)\n";
    return kExitUsage;
  }
  try {
    check_parsed(app, c);
  } catch (const UsageError& e) {
    std::cerr << "error: " << e.what() << " (see " << app.get_name() << " --help)\n";
    return kExitUsage;
  }
  if (c.threads > 0) omp_set_num_threads(c.threads);
  int rc = kExitInput;
  try {
    c.outputs.begin(app, c);
    c.outputs.check();
    rc = body();
  } catch (const UsageError& e) {
    std::cerr << "error: " << e.what() << " (see " << app.get_name() << " --help)\n";
    return kExitUsage;
  } catch (const StateError& e) {
    std::cerr << "error: " << (c.state_file.empty() ? "" : c.state_file + ": ") << e.what() << "\n";
    return kExitInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory (the input or the requested sizes are too large for this machine)\n";
    return kExitInput;
  } catch (const std::length_error&) {
    // A container asked for more than it can hold ("vector::_M_default_append"):
    // the same as running out of memory, never the library's text.
    std::cerr << "error: out of memory (a size derived from the input or the flags is too large to allocate)\n";
    return kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitInput;
  }
  if (rc == 0) c.outputs.remove_stale_temporaries();
  return rc;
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
  // The content of every file the command names, so that a checkpoint does
  // not continue on an input that changed since (a rerun upstream step).
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-o" || a == "--out") { ++i; continue; }
    if (a.rfind("--out=", 0) == 0) continue;
    struct stat st;
    if (stat(a.c_str(), &st) == 0 && S_ISREG(st.st_mode)) s += "sha256:" + sha256_file(a) + " ";
  }
  return s;
}

std::string checkpoint_path(const std::string& out) {
  const std::string ext = ".h5";
  if (out.size() > ext.size() && out.compare(out.size() - ext.size(), ext.size(), ext) == 0)
    return out.substr(0, out.size() - ext.size()) + ".ckpt.h5";
  return out + ".ckpt.h5";
}

void remove_checkpoint(const std::string& out, const std::string& fp) {
  const std::string ckpt = checkpoint_path(out);
  struct stat st;
  if (::stat(ckpt.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return;
  try {
    const H5Reader r(ckpt);
    if (!r.has_attr("/run", "checkpoint_of") || r.attr_string("/run", "checkpoint_of") != fp) return;
  } catch (const std::exception&) {
    return;  // not an HDF5 file, or not one of ours: not ours to remove
  }
  std::remove(ckpt.c_str());
  const std::string xmf = xdmf_path(ckpt);
  if (non_regular_kind(xmf).empty()) std::remove(xmf.c_str());
}

std::string save_prefix(const std::string& prefix, const std::string& out) {
  if (!prefix.empty()) return prefix;
  const std::string ext = ".h5";
  if (out.size() > ext.size() && out.compare(out.size() - ext.size(), ext.size(), ext) == 0)
    return out.substr(0, out.size() - ext.size());
  return out;
}

std::vector<double> parse_list(const std::string& text, const std::string& flag) {
  std::vector<double> v;
  // Commas separate items: an empty one ("0,,0.1", "0,0.1,", ",0.1") is an error.
  if (text.find(',') != std::string::npos) {
    size_t start = 0;
    while (true) {
      const size_t end = std::min(text.find(',', start), text.size());
      const std::string item = text.substr(start, end - start);
      if (item.find_first_not_of(" \t\n") == std::string::npos)
        throw UsageError(flag + ": empty item in the list '" + text + "'");
      if (end == text.size()) break;
      start = end + 1;
    }
  }
  std::string t = text;
  for (char& ch : t) if (ch == ',') ch = ' ';
  std::istringstream in(t);
  std::string tok;
  while (in >> tok) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(x))
      throw UsageError(flag + ": '" + tok + "' is not a finite number");
    v.push_back(x);
  }
  return v;
}

}  // namespace lab::cli

namespace lab::cli {

// ---------------------------------------------------------------- dynamic runs

namespace {

RunOptions run_options(const Common& c, const std::string& fp, const DynamicRun& run) {
  const std::string tool = c.name();
  RunOptions o;
  o.max_steps = c.max_steps;
  o.checkpoint_every = c.checkpoint_every;
  const std::string ckpt = checkpoint_path(c.out);
  o.checkpoint = [ckpt, fp, &run](const State& s) {
    State copy = s;
    RunProgress(copy).checkpoint_of = fp;
    run.write(ckpt, copy, run.checkpoint_extra);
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

}  // namespace

DynamicRun::DynamicRun(Common& c, std::vector<std::string> inputs, std::optional<int64_t> seed)
    : c_(c),
      fingerprint(cli::fingerprint(c.argc, c.argv)),
      provenance(c.provenance(std::move(inputs), seed)),
      options(run_options(c, fingerprint, *this)),
      save([this](const std::string& label, const State& s) { write(c_.outputs.saved_state(label), s); }) {}

void DynamicRun::write(const std::string& path, const State& state,
                       const std::function<void(H5Writer&)>& extra) const {
  write_state(path, state, provenance, extra);
}

bool DynamicRun::resume(State& state) const {
  if (!c_.resume) return false;
  const std::string ckpt = checkpoint_path(c_.out);
  if (access(ckpt.c_str(), F_OK) != 0) return false;
  auto start_anew = [&](const std::string& why) {
    if (!c_.quiet) std::fprintf(stderr, "note: %s: %s; starting anew (the run's checkpoints replace it)\n",
                                ckpt.c_str(), why.c_str());
    return false;
  };
  State s;
  try {
    s = read_state(ckpt);
  } catch (const InputError& e) {
    return start_anew(std::string("unreadable (") + e.what() + ")");
  }
  {
    RunProgress progress(s);
    if (!progress.checkpoint_of.has() || progress.checkpoint_of.get() != fingerprint)
      return start_anew("written by another command or from input files that have changed since");
    progress.checkpoint_of.erase();
  }
  state = std::move(s);
  return true;
}

State DynamicRun::start(const std::string& input) const {
  State s;
  if (resume(s)) return s;
  s = read_state(input);
  s.run_values.clear();
  s.run_text.clear();
  s.history = History{};
  return s;
}

void DynamicRun::finish(const State& state, bool target_reached, const std::function<void(H5Writer&)>& extra) const {
  if (options.progress && isatty(STDERR_FILENO)) std::fputc('\n', stderr);
  write(c_.out, state, extra);
  if (target_reached) remove_checkpoint(c_.out, fingerprint);
  else options.checkpoint(state);
}

}  // namespace lab::cli

namespace lab::cli {

// ---------------------------------------------------------------- outputs

void Outputs::begin(const CLI::App& app, const Common& c) {
  app_ = &app;
  entries_.clear();
  saved_.clear();
  declared_.clear();
  // The options whose values name outputs (or their prefix), never inputs,
  // whether or not the tool has declared them yet.
  output_flags_ = {"--out", "--save-prefix", "--plot"};
  add(c.out, "--out " + c.out);
  if (c.xdmf && xdmf_path(c.out) == c.out)
    throw UsageError("--out " + c.out + ": the .xmf written beside it would be the file itself; name it .h5");
  if (c.xdmf) add(xdmf_path(c.out), xdmf_path(c.out) + " (the .xmf of --out)");
  if (c.kind == Kind::Dynamic) {
    // Reserved in any case (a finished run removes it); written only when a
    // step budget or periodic checkpoints are asked for.
    const bool written = c.max_steps > 0 || c.checkpoint_every > 0;
    const std::string ckpt = checkpoint_path(c.out);
    add(ckpt, ckpt + " (the checkpoint of --out)", written);
    add(xdmf_path(ckpt), xdmf_path(ckpt) + " (the checkpoint's .xmf)", written);
  }
}

void Outputs::add(const std::string& path, const std::string& what, bool written) {
  entries_.push_back({path, what, written});
}

void Outputs::file(const std::string& path, const std::string& flag) {
  if (path.empty()) throw UsageError(flag + ": empty file name");
  if (std::find(output_flags_.begin(), output_flags_.end(), flag) == output_flags_.end()) output_flags_.push_back(flag);
  add(path, flag + " " + path);
}

void Outputs::states(const std::string& prefix, const std::vector<std::string>& labels) {
  prefix_ = prefix;
  for (const std::string& l : labels) {
    const std::string h5 = prefix + "_" + l + ".h5";
    declared_.push_back(h5);
    add(h5, h5 + " (a saved state)");
    add(xdmf_path(h5), xdmf_path(h5) + " (the .xmf of a saved state)");
  }
}

namespace {

struct Input {
  std::string path, label;
};

}  // namespace

// `fresh` against the file system, each other, `earlier` and the inputs.
void Outputs::check_new(const std::vector<Entry>& fresh, const std::vector<Entry>& earlier) const {
  for (const Entry& e : fresh) {
    const std::string name = std::filesystem::path(e.path).filename().string();
    if (name.empty() || name == "." || name == "..") throw UsageError(e.what + ": names a directory, not a file");
    const std::string kind = non_regular_kind(e.path);
    if (!kind.empty()) throw UsageError(e.what + ": exists and is not a regular file (" + kind + ")");
  }
  for (size_t j = 0; j < fresh.size(); ++j) {
    for (const Entry& e : earlier)
      if (same_file(e.path, fresh[j].path))
        throw UsageError(fresh[j].what + " is also " + e.what + "; give each output its own name");
    for (size_t i = 0; i < j; ++i)
      if (same_file(fresh[i].path, fresh[j].path))
        throw UsageError(fresh[j].what + " is also " + fresh[i].what + "; give each output its own name");
  }
  std::vector<Input> inputs;
  if (app_) {
    for (const CLI::Option* opt : app_->get_options()) {
      bool output = false;
      for (const std::string& f : output_flags_) output = output || opt->check_name(f);
      if (output) continue;
      for (const std::string& text : opt->results()) {
        struct stat st;
        if (text.empty() || ::stat(text.c_str(), &st) != 0) continue;
        inputs.push_back({text, opt->nonpositional() ? opt->get_name() + " " + text : text});
      }
    }
  }
  for (const Entry& e : fresh)
    for (const Input& in : inputs)
      if (same_file(e.path, in.path))
        throw UsageError(e.what + " is also an input (" + in.label + "); write the output elsewhere");
  for (const Entry& e : fresh)
    if (e.written) check_creatable(e.path);
}

void Outputs::check() { check_new(entries_, {}); }

std::string Outputs::saved_state(const std::string& label) {
  const std::string h5 = prefix_ + "_" + label + ".h5";
  for (const std::string& s : saved_)
    if (s == h5 || same_file(s, h5))
      throw UsageError(h5 + ": this run would save a second state under this name, replacing the first");
  if (std::find(declared_.begin(), declared_.end(), h5) == declared_.end()) {
    // A name that depends on the run: checked now, before it is written.
    const std::vector<Entry> fresh = {{h5, h5 + " (a saved state)"},
                                      {xdmf_path(h5), xdmf_path(h5) + " (the .xmf of a saved state)"}};
    check_new(fresh, entries_);
    entries_.insert(entries_.end(), fresh.begin(), fresh.end());
  }
  saved_.push_back(h5);
  return h5;
}

void Outputs::remove_stale_temporaries() const {
  for (const Entry& e : entries_) {
    try {
      lab::remove_stale_temporaries(e.path);
    } catch (const std::exception&) {
      // best effort: a directory that cannot be listed keeps its files
    }
  }
}

}  // namespace lab::cli
