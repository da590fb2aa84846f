# Shared definitions of the chapter pipelines (chapter3.mk, chapter4.mk,
# chapter5.mk). Each chapter file includes this one first; the guard makes the
# top-level `-include pipelines/*.mk` harmless.
#
#   SCALE=ci|demo|thesis     which parameter file to read (default ci)
#   SCALE_FILE=my-soil.mk    a copy of a scale file with your own values
#                            (outputs go to out/<chapter>/$(SCALE)/)
#   RUN='srun -n1 -c4'       prefix of every heavy command (DEM tools, analyses)
#   THREADS=N                --threads N for every tool (default: the tool's,
#                            i.e. OMP_NUM_THREADS or all cores)
#   OUT_ROOT=dir             root of the outputs (default out)
#
# Incremental recomputation: every scale parameter has a stamp file
# out/<chapter>/<scale>/.params/<NAME>.param holding its value. The stamp is
# rewritten only when the value changes, so a target that lists the stamps of
# the parameters its command uses is remade exactly when one of them changes
# (GNU make re-reads the stamp's time after its recipe). Tools are order-only
# prerequisites: rebuilding a tool (e.g. a new commit) does not rerun the
# studies; `make chapterN-clean` does.

ifndef LAB_PIPELINES_COMMON
LAB_PIPELINES_COMMON := 1

SCALE ?= ci
SCALE_FILE ?= pipelines/scales/$(SCALE).mk
ifeq ($(wildcard $(SCALE_FILE)),)
  $(error SCALE=$(SCALE): no scale file $(SCALE_FILE) (pipelines/scales/ has ci, demo, thesis; or give SCALE_FILE=path))
endif
include $(SCALE_FILE)

OUT_ROOT ?= out
RUN ?=
THREADS ?=
PYTHON ?= /usr/bin/python3
QUIET ?= --quiet
# Extra flags for the dynamic tools (the thesis scale file sets
# --checkpoint-every K --resume so that an interrupted run continues).
DYN_FLAGS ?=

CH3_DIR := $(OUT_ROOT)/chapter3/$(SCALE)
CH4_DIR := $(OUT_ROOT)/chapter4/$(SCALE)
CH5_DIR := $(OUT_ROOT)/chapter5/$(SCALE)
OL_DIR := $(OUT_ROOT)/outlook/$(SCALE)

comma := ,
empty :=
space := $(empty) $(empty)
# 0.2 0.35 -> 0.2,0.35
csv = $(subst $(space),$(comma),$(strip $(1)))

# Non-empty under make -n: a recipe that runs a sub-make (so make -n runs it)
# and decides its next step from its own results prints what it would do
# instead (cones.mk's rounds, stabmap.mk's bisection).
dry_run = $(findstring n,$(firstword -$(MAKEFLAGS)))

# The command of a tool: RUN prefix, binary, common flags.
tool = $(RUN) $(BINDIR)/$(1) $(QUIET) $(if $(THREADS),--threads $(THREADS))
# Order-only prerequisite on the tools a target runs.
uses = | $(foreach t,$(1),$(BINDIR)/$(t))

# $(call params,DIR,NAME...): the stamp files of scale parameters NAME...
params = $(foreach v,$(2),$(1)/.params/$(v).param)

# Stamps and results named only by pattern rules would otherwise be deleted
# as intermediates (the tools write atomically, so keeping them on an
# interrupt is safe).
.PRECIOUS: $(OUT_ROOT)/%.param $(OUT_ROOT)/%.h5
$(OUT_ROOT)/%.param: FORCE
	@mkdir -p $(@D); v='$($(notdir $*))'; \
	if [ ! -f $@ ] || [ "$$(cat $@)" != "$$v" ]; then printf '%s\n' "$$v" > $@; fi

# Directional analysis (thesis 4.2.2): one probe per direction theta from one
# equilibrium state, then w2env over the directions.
# $(call directional,DIR,NAME,INPUT,PROBE_ARGS,PARAM_VARS,THETAS,ELASTIC_FILES)
#   probes DIR/probe/NAME/theta<t>.h5, envelope DIR/envelope/NAME.h5 (+ .svg).
# PARAM_VARS: the scale variables PROBE_ARGS uses plus the THETAS list's name.
define directional
$(1)/probe/$(2)/theta%.h5: $(3) $(call params,$(1),$(5)) | $(BINDIR)/probe
	@mkdir -p $$(@D)
	$(call tool,probe) $$< --theta $$* $(4) $(DYN_FLAGS) -o $$@
$(1)/envelope/$(2).h5: $(foreach t,$(6),$(1)/probe/$(2)/theta$(t).h5) $(7) $(call params,$(1),$(5)) | $(BINDIR)/w2env
	@mkdir -p $$(@D)
	$(call tool,w2env) $(foreach t,$(6),$(1)/probe/$(2)/theta$(t).h5) $(if $(7),--elastic $(7)) -o $$@ --plot $$(@:.h5=.svg)
endef

# The internal stability of a state's grading (porenet's /grading: the mass
# PSD with the Kezdi, Kenney-Lau and Li-Fannin criteria, thesis sec. 2.1):
# $(call grading,DIR) makes DIR/grading/<path>.h5 by porenet on DIR/<path>.h5
# (the criteria depend on the radii only: a state whose radii a pore network
# of the chapter already covers needs none).
define grading
$(1)/grading/%.h5: $(1)/%.h5 $(call uses,porenet)
	@mkdir -p $$(@D)
	$(call tool,porenet) $$< -o $$@
endef

# Report generator (pure python; /usr/bin/python3 with h5py and matplotlib,
# which `make deps` installs: the reports have it as an order-only prerequisite).
REPORT_PY := $(wildcard pipelines/report/*.py)
report = $(PYTHON) pipelines/report/report.py --chapter $(1) --scale $(SCALE) --dir $(2)

# The 3D pictures of the reports: ParaView (pvbatch, on an Xvfb of its own;
# Debian packages paraview and xvfb) renders them from the .xmf files with
# pipelines/report/render.py, one picture per figure in DIR/pictures/.
# Without pvbatch or Xvfb no picture is a target and the report lists them as
# not rendered (PVBATCH= turns rendering off).
PVBATCH ?= $(shell command -v pvbatch 2>/dev/null)
XVFB ?= $(shell command -v Xvfb 2>/dev/null)
export PVBATCH XVFB
RENDER_PY := pipelines/report/render.py
# $(call pictures,PNG...): the pictures, when they can be rendered.
pictures = $(if $(and $(PVBATCH),$(XVFB)),$(1))
# $(call render,VIEW,PANEL... [FLAGS]): renders the target $@; renders take
# turns, are retried, time-limited and leave no X server behind
# (pipelines/report/headless_render.sh says why each).
render = @echo "render.py $(1) $@"; pipelines/report/headless_render.sh $@ $(1) $(2)


.PHONY: all-chapters test-pipelines test-chapters test-slurm
all-chapters: chapter3 chapter4 chapter5

# Incremental-recomputation tests on a tiny scale (tests/pipelines/tiny.mk).
test-pipelines: $(TOOL_BINS) | deps
	@set -e; n=0; for t in tests/pipelines/test_*.sh; do n=$$((n+1)); \
	  echo "== $$t"; bash $$t; done; echo "test-pipelines: $$n scripts passed"

# All three chapters at SCALE=ci from scratch in a scratch OUT_ROOT, then the
# reports checked in headless Chromium.
test-chapters: $(TOOL_BINS) | deps
	bash tests/pipelines/chapters_ci.sh

# A one-node Slurm cluster on this machine runs a small directional analysis
# through srun and must give the local run's files (tests/pipelines/slurm.sh).
test-slurm: $(TOOL_BINS)
	bash tests/pipelines/slurm.sh

endif
