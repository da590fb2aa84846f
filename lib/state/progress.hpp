// The progress records of the tools: what each one keeps in /run (results and
// the phase information a resumed run continues from). Each field is declared
// once, as a member of its tool's record, with its name, unit and meaning;
// the same declaration gives its typed access, the checks the state reader
// applies to it (lib/io/state_file.cpp) and its row in the /run table of
// data-schema/README.md (compared by tests/test_progress.cpp).
//
// A record is a typed view of State::run_values / run_text, which stay the
// storage underneath: every assignment lands in the state at once, so a
// checkpoint or saved state written at any point holds it, and fields no
// record declares (seep's results, erode's copy of its input's) pass through
// unchanged. Numbers are stored as float64, text as strings.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "state/state.hpp"

namespace lab {

// One declared field, as documented and checked.
struct ProgressField {
  enum class Kind {
    Real,    // double, finite
    Count,   // int64_t >= 0, stored as an integral float64
    Code,    // int in [lo, hi] (a phase), stored as an integral float64
    Flag,    // bool, stored as 0 or 1
    Triple,  // Vec3, stored as three finite float64 NAME_x, NAME_y, NAME_z
    Text,    // std::string
  };
  std::string name;
  Kind kind = Kind::Real;
  std::string unit;  // "-" for codes, flags and text; /run attributes have no unit companions on disk
  std::string description;
  int lo = 0, hi = 0;  // Code only

  // The attribute names on disk: {name}, or name_x, name_y, name_z.
  std::vector<std::string> attributes() const;
  // Schema type and constraints of each attribute (data-schema/state-v1.schema syntax).
  std::string schema_type() const;
  std::string schema_constraints() const;
};

// Base of the records: binds the fields to a state and lists their
// declarations in declaration order. Not copyable (the fields point back at it).
class ProgressRecord {
 public:
  ProgressRecord(const ProgressRecord&) = delete;
  ProgressRecord& operator=(const ProgressRecord&) = delete;
  const std::vector<ProgressField>& fields() const { return fields_; }

 protected:
  explicit ProgressRecord(State& state) : state_(state) {}

 private:
  template <class T>
  friend class Field;
  State& state_;
  std::vector<ProgressField> fields_;
};

// A typed field: double, int64_t (count), int (code), bool, Vec3 or std::string.
template <class T>
class Field {
 public:
  Field(ProgressRecord* record, const char* name, const char* unit, const char* description);
  // A code in [lo, hi].
  Field(ProgressRecord* record, const char* name, const char* description, int lo, int hi);

  bool has() const;
  // The stored value; std::runtime_error "/run@NAME: missing" when absent.
  T get() const;
  T get_or(const T& otherwise) const { return has() ? get() : otherwise; }
  Field& operator=(const T& value);
  void erase();

 private:
  State& state_;
  std::string name_;
};

// /run of every dynamic tool (the ones built on lib/dem/runner.hpp).
struct RunProgress : ProgressRecord {
  explicit RunProgress(State& s) : ProgressRecord(s) {}
  Field<int64_t> run_steps{this, "run_steps", "1",
                           "DEM steps of this tool's run, resumes included; present from the first step on"};
  Field<bool> target_reached{this, "target_reached", "-",
                             "1 when the tool's goal was met, 0 when `--max-steps` stopped it"};
  Field<double> funb{this, "funb", "1", "F_unb (eq. 4.1) at the end"};
  Field<std::string> checkpoint_of{this, "checkpoint_of", "-",
                                   "checkpoints only: the command and input hashes `--resume` must match"};

  // A state that has taken steps in this tool (a checkpoint) continues its
  // run: wall settings and the start-of-run records are kept.
  bool resumed() const { return run_steps.has(); }
};

// gen-sample (lib/dem/sample_prep.cpp).
struct SampleProgress : RunProgress {
  explicit SampleProgress(State& s) : RunProgress(s) {}
  enum Phase { kExpansion = 1, kDensification = 2, kFinalEquilibrium = 3, kDone = 4 };
  Field<int> phase{this, "phase", "1 radius expansion, 2 densification, 3 final equilibrium, 4 done", kExpansion,
                   kDone};
  Field<double> friction_initial{this, "friction_initial", "deg",
                                 "interparticle friction of the material, restored after densification"};
  Field<double> timestep_radius{this, "timestep_radius", "m", "smallest radius the time step was last chosen for"};
  Field<double> coordination{this, "coordination", "1", "2 x contacts / particles at the last check (growth rate)"};
  Field<int64_t> level_start{this, "level_start", "1", "`run_steps` when the current friction level began"};
  Field<bool> void_ratio_reached{this, "void_ratio_reached", "-",
                                 "with `--void-ratio`: 1 when densification reached the target"};
  Field<double> void_ratio_at_target{this, "void_ratio_at_target", "1",
                                     "with `--void-ratio`: void ratio at the end of densification"};
  Field<double> friction_at_target{this, "friction_at_target", "deg",
                                   "with `--void-ratio`: friction at the end of densification"};
};

// triaxial (lib/dem/loading.cpp).
struct TriaxialProgress : RunProgress {
  explicit TriaxialProgress(State& s) : RunProgress(s) {}
  enum Phase { kIsotropic = 1, kAxial = 2, kDone = 3 };
  Field<int> phase{this, "phase", "1 isotropic compression, 2 axial compression, 3 done", kIsotropic, kDone};
  Field<double> axial_start_time{this, "axial_start_time", "s", "time at which the axial stage began"};
  Field<int64_t> next_eta{this, "next_eta", "1", "`--save-eta` values saved so far (after the first save)"};
  Field<int64_t> next_strain{this, "next_strain", "1", "`--save-strain` values saved so far (after the first save)"};
  Field<int64_t> saved_eta_count{this, "saved_eta_count", "1", "states saved for `--save-eta` (at the end)"};
  Field<int64_t> saved_strain_count{this, "saved_strain_count", "1", "states saved for `--save-strain` (at the end)"};
  Field<double> peak_eta{this, "peak_eta", "1", "largest q/p of the history (at the end)"};
};

// stabilize (lib/dem/loading.cpp, tools/stabilize.cpp).
struct StabilizeProgress : RunProgress {
  explicit StabilizeProgress(State& s) : RunProgress(s) {}
  Field<Vec3> target_stress{this, "target_stress", "Pa",
                            "the held stresses: the input's, or those of `--eta` and `--confining`"};
  Field<Vec3> start_length{this, "start_length", "m", "box edge lengths of the input"};
  Field<double> delayed_strain_xx{this, "delayed_strain_xx", "1",
                                  "strain xx since the input, contraction positive (at the end)"};
  Field<double> delayed_strain_yy{this, "delayed_strain_yy", "1", "strain yy since the input (at the end)"};
  Field<double> delayed_strain_zz{this, "delayed_strain_zz", "1", "strain zz since the input (at the end)"};
  Field<double> delayed_strain_v{this, "delayed_strain_v", "1", "volumetric strain, the sum of the three"};
};

// probe (lib/directional/stress_probe.cpp).
struct ProbeProgress : RunProgress {
  explicit ProbeProgress(State& s) : RunProgress(s) {}
  enum Phase { kStiffness = 0, kRamp = 1, kHold = 2, kDone = 3 };
  Field<int> probe_phase{this, "probe_phase",
                         "0 stiffness stages, 1 stress ramp, 2 hold, 3 done (a budget stop before the ramp "
                         "keeps 0)",
                         kStiffness, kDone};
  Field<double> original_friction_angle{this, "original_friction_angle", "deg", "friction of the input"};
  Field<double> original_young_modulus{this, "original_young_modulus", "Pa", "Young modulus of the input"};
  Field<double> original_timestep{this, "original_timestep", "s", "time step of the input"};
  Field<int64_t> stiffness_stage{this, "stiffness_stage", "1", "current stage of the stiffness change (0: none)"};
  Field<Vec3> hold_stress{this, "hold_stress", "Pa", "wall stresses of the input, held during stiffness stages"};
  Field<Vec3> probe_initial_stress{this, "probe_initial_stress", "Pa", "wall stresses when the ramp began"};
  Field<Vec3> probe_initial_length{this, "probe_initial_length", "m", "box edge lengths when the ramp began"};
  Field<double> probe_start_time{this, "probe_start_time", "s", "time at which the ramp began"};
};

// seep (lib/flow/seep.cpp, tools/seep.cpp): the results, repeated from the
// output's root attributes (data-schema/seep-v1.schema), and in coupled mode
// the start of the flow, which a resumed run keeps.
struct SeepProgress : RunProgress {
  explicit SeepProgress(State& s) : RunProgress(s) {}
  Field<double> permeability{this, "permeability", "m^2", "k = Q mu l / (A p0), as the output's root attribute"};
  Field<double> flux_in{this, "flux_in", "m^3/s", "flux from the upstream cells into the sample"};
  Field<double> flux_out{this, "flux_out", "m^3/s", "flux from the sample into the downstream cells"};
  Field<double> upstream_pressure{this, "upstream_pressure", "Pa", "p0 = I rho_f g l (eq. 3.17)"};
  Field<double> eroded_mass{this, "eroded_mass", "kg", "mass of the particles extracted (coupled `--extract`)"};
  Field<int64_t> triangulations{this, "triangulations", "1", "triangulations of the whole run"};
  Field<int64_t> solves{this, "solves", "1", "pressure solves of the whole run"};
  Field<double> seep_start_time{this, "seep_start_time", "s", "coupled: the state time when the flow started"};
  Field<double> seep_upstream_pressure{this, "seep_upstream_pressure", "Pa",
                                       "coupled: p0 of the box when the flow started, kept by a resumed run"};
};

// erode (tools/erode.cpp): a static tool; its output keeps its input's /run beside these.
struct ErodeProgress : ProgressRecord {
  explicit ErodeProgress(State& s) : ProgressRecord(s) {}
  Field<int64_t> removed{this, "removed", "1", "particles removed"};
  Field<int64_t> added{this, "added", "1", "particles added"};
  Field<int64_t> pores_shrunk{this, "pores_shrunk", "1",
                              "with `--add-rattlers`: pores whose sphere was shrunk to clear the particles"};
};

// The declarations by tool (the name written to /provenance@tool).
struct ToolProgress {
  std::string tool;
  std::vector<ProgressField> fields;
  size_t common = 0;  // the first `common` fields are RunProgress's
};
// Every tool with a record, in the order of the pipeline.
const std::vector<ToolProgress>& tool_progress();
const ToolProgress* tool_progress(const std::string& tool);  // nullptr if the tool declares none

}  // namespace lab
