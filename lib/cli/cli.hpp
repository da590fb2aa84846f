// Command-line plumbing shared by the tools: the flags every tool has (-o,
// --threads, --quiet, --version; --seed; --max-steps, --checkpoint-every,
// --resume for the dynamic tools), numeric and input-file validators, the
// plan of the files a run writes (checked against its inputs and the file
// system before it starts), one-line "error:" reporting with exit codes,
// progress lines on stderr, and checkpoint/resume handling for the dynamic
// tools.
#pragma once
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/tools.hpp"
#include "dem/runner.hpp"
#include "io/state_file.hpp"
#include "state/state.hpp"

namespace lab::cli {

// Exit codes: 0 success, 1 bad input or failure, 2 bad command line.
inline constexpr int kExitInput = 1;
inline constexpr int kExitUsage = 2;

// Validators for numeric flags. Each refuses NaN and infinities and prints
// its bounds as %g ("--rate: -1 is not > 0").
CLI::Validator positive();                   // > 0
CLI::Validator non_negative();               // >= 0
CLI::Validator at_least(double lo);          // >= lo
CLI::Validator range(double lo, double hi);  // [lo, hi]
// A size flag (bins, rows): > 0, and `bytes_each` x the value must fit in
// this machine's physical memory ("--profile-bins: 2e+09: needs at least
// 179 GiB of memory (96 bytes a bin); this machine has 23.5 GiB"), as
// gen-sample's --count is checked. Integer flags are also checked by
// run_tool: decimal digits only, within 64 bits.
CLI::Validator size(double bytes_each, const char* unit);

// An input file: it exists and is a regular file (never opened here: a FIFO
// or a device is refused unread). Every option naming an input uses it.
CLI::Validator existing_file();

struct Common;

// Every file a run writes, declared before the run starts: the output (-o)
// and its .xmf, the checkpoint of a dynamic tool and its .xmf (run_tool
// declares those), saved states PREFIX_<label>.h5 with their .xmf, other side
// outputs such as a plot (the tool declares those, then calls check()).
// check() refuses, with exit 2, a declared file that exists and is not a
// regular file (a device, FIFO, socket or directory), two declared files that
// are one, and a declared file that is one of the inputs (any option value
// naming an existing file, compared by device and inode or by resolved
// path); then, with exit 1, a file that could not be created (missing or
// read-only directory, name too long).
class Outputs {
 public:
  // A side output named by `flag` (a plot): no .xmf beside it.
  void file(const std::string& path, const std::string& flag);
  // The states saved as PREFIX_<label>.h5 (each with its .xmf) whose labels
  // are known before the run; `prefix` is already resolved (save_prefix).
  void states(const std::string& prefix, const std::vector<std::string>& labels);
  // Validates every declared file (UsageError / InputError).
  void check();
  // The path of the saved state PREFIX_<label>.h5, to be written now. A
  // label that was not declared (its name depends on the run: a step, a
  // burst time) is checked here as check() checks the declared ones, and any
  // name saved a second time by this run is refused (UsageError), so that a
  // saved state never silently replaces the output, an input or another
  // saved state.
  std::string saved_state(const std::string& label);
  // After a finished run: removes temporaries of every declared or saved
  // name left by processes that no longer run.
  void remove_stale_temporaries() const;

 private:
  struct Entry {
    std::string path, what;
    bool written = true;  // false: only reserved (a checkpoint this run will not write)
  };
  friend int run_tool(CLI::App&, Common&, int, char**, const std::function<int()>&);
  void begin(const CLI::App& app, const Common& c);
  void add(const std::string& path, const std::string& what, bool written = true);
  void check_new(const std::vector<Entry>& fresh, const std::vector<Entry>& earlier) const;
  const CLI::App* app_ = nullptr;
  std::vector<Entry> entries_;
  std::vector<std::string> output_flags_;  // options whose values are outputs, not inputs
  std::string prefix_;
  std::vector<std::string> declared_;  // saved-state paths declared by states()
  std::vector<std::string> saved_;     // saved-state paths returned so far
};

using Kind = ToolKind;

struct Common {
  // The tool's row of core/tools.def: its name and kind.
  explicit Common(ToolId id) : tool(id), kind(tool_info(id).kind) {}
  ToolId tool;
  std::string out;
  int threads = 0;  // 0: OMP_NUM_THREADS or all cores
  bool quiet = false;
  std::optional<uint64_t> seed;
  // Dynamic tools only.
  int64_t max_steps = 0;
  int64_t checkpoint_every = 0;
  bool resume = false;
  Kind kind;                 // from the table
  bool xdmf = true;          // the output has an .xmf beside it (false: autocorr, w2env)
  Outputs outputs;           // the files the run writes
  // The state file a tool works on, set by the tool: prefixes the messages
  // of a StateError ("in.h5: /particles/position: ...").
  std::string state_file;
  // The command line, set by run_tool.
  int argc = 0;
  char** argv = nullptr;

  const char* name() const { return tool_name(tool); }
  // The CLI11 description: "NAME: text".
  std::string about(const std::string& text) const { return std::string(name()) + ": " + text; }
  // What wrote the output: this tool, its command line, `inputs` (their
  // SHA-256 is recorded), the thread count and the seed when it has one.
  Provenance provenance(std::vector<std::string> inputs, std::optional<int64_t> seed = std::nullopt) const;
};

// Adds --out/-o, --threads, --quiet, --version (and --seed when `seeded`,
// and --max-steps, --checkpoint-every, --resume for dynamic tools:
// DynamicRun).
void add_common(CLI::App& app, Common& c, bool seeded = false);

// A flag that was renamed: `old_flag`, given with or without a value, is
// refused (exit 2) with "error: OLD: renamed NEW ...", `why` appended, and
// never taken to mean something else. Hidden from --help: the tool's
// description says what the old spelling became.
void add_renamed(CLI::App& app, const std::string& old_flag, const std::string& new_flag, const std::string& why);

// Runs a tool body: parses with CLI11 (help/version exit 0), refuses a
// non-finite number given to any flag, an empty value given to a numeric
// flag, an integer that is not plain decimal or does not fit in 64 bits, and
// an empty -o (exit 2), declares the output, its .xmf and (dynamic tools)
// the checkpoint pair in c.outputs and checks them, applies the thread
// count, runs the body and turns exceptions into one "error: ..." line:
// UsageError exits 2, everything else 1 (out of memory and oversized
// containers included). A body that returns 0 has the stale temporaries of
// its outputs removed.
int run_tool(CLI::App& app, Common& c, int argc, char** argv, const std::function<int()>& body);

// The full command line, shell-quoted, for provenance.
std::string command_line(int argc, char** argv);
// The command line without the run-control flags (--resume, --max-steps,
// --threads, --checkpoint-every, --quiet), followed by the SHA-256 of every
// argument that names an existing file (except the output): a checkpoint may
// only be resumed by the same command on inputs of the same content.
std::string fingerprint(int argc, char** argv);
int thread_count();

// Checkpoint file beside the output: a/b.h5 -> a/b.ckpt.h5.
std::string checkpoint_path(const std::string& out);
// Removes the checkpoint of `out` and its .xmf when the checkpoint was
// written by this command on these inputs (its /run@checkpoint_of is
// `fingerprint`); any other file of that name is left alone.
void remove_checkpoint(const std::string& out, const std::string& fingerprint);
// Prefix of the states a tool saves beside its output: `prefix` when given,
// else the output path without ".h5".
std::string save_prefix(const std::string& prefix, const std::string& out);

// Parses "0.1,0.2 0.3" (commas or spaces) into finite numbers; UsageError
// naming `flag` otherwise, also for an empty item ("0,,0.1", "0,0.1,").
std::vector<double> parse_list(const std::string& text, const std::string& flag);

// The plumbing of one run of a dynamic tool, stated once: the fingerprint a
// checkpoint must match (fingerprint()), the provenance of every file it
// writes, the writer, the start state, the run options and the finishing
// step. Built in the tool's body (after run_tool has parsed the command line);
// not copyable (the run options refer to it).
class DynamicRun {
  Common& c_;  // first: the members below are built from it

 public:
  // `inputs` are recorded in /provenance with their SHA-256; `seed` when the
  // run has one.
  DynamicRun(Common& c, std::vector<std::string> inputs, std::optional<int64_t> seed = std::nullopt);
  DynamicRun(const DynamicRun&) = delete;
  DynamicRun& operator=(const DynamicRun&) = delete;

  const std::string fingerprint;
  const Provenance provenance;
  // Added to every checkpoint (a coupled seep's flow state); may be set or
  // changed at any time before the run writes one.
  std::function<void(H5Writer&)> checkpoint_extra;
  // Budget (--max-steps), the checkpoint writer (--checkpoint-every: atomic,
  // tagged with the fingerprint, with checkpoint_extra) and a progress line on
  // stderr unless --quiet (a terminal: one line rewritten twice a second; a
  // log file: a new line every 30 s, so that short runs leave none).
  const RunOptions options;
  // Writes the state saved under `label` (Outputs::saved_state) with the
  // provenance: the SaveState of the loading programs.
  const SaveState save;

  // Writes `state` to `path` with the provenance and `extra`.
  void write(const std::string& path, const State& state, const std::function<void(H5Writer&)>& extra = {}) const;
  // Loads the checkpoint when --resume is given and one exists for this
  // command and these inputs; returns false (state untouched) otherwise. A
  // checkpoint of another command or of other inputs, or one that cannot be
  // read, is left in place with a note on stderr: the run starts anew and its
  // own checkpoints replace it.
  bool resume(State& state) const;
  // The state the run starts from: its checkpoint when resuming, else the
  // input file with the previous tool's results (/run, /history) cleared.
  State start(const std::string& input) const;
  // Writes the output (with `extra`). When the target was not reached (step
  // budget used up) a checkpoint is also left so that --resume can go on;
  // otherwise the command's checkpoint (and its .xmf) is removed
  // (remove_checkpoint).
  void finish(const State& state, bool target_reached, const std::function<void(H5Writer&)>& extra = {}) const;
};

}  // namespace lab::cli
