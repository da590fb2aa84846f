# make convergence [SCALE=ci|demo|thesis] [RUN=...] [-j N]: the decisive
# experiments of chapters 3-5 at a ladder of sample sizes (and, for chapter 4,
# of tolerances), each rung the chapter's own experiment made by the chapter's
# own rules (a sub-make of this Makefile with the count, the seed and the
# tolerances overridden and OUT_ROOT set to the rung's directory), written
# under out/convergence/<scale>/:
#
#   n<N>_s<k>/                   rung: N particles, draw k (seed = the chapter's seed + k)
#   n<N>_s<k>_f<F>/              rung of the tolerance ladder: every F_unb of chapter 4 set to F
#     chapter4/<scale>/...       sample.h5, triaxial.h5, stable/eta<v>.h5, probe/eta<v>/theta<t>.h5
#                                (v of CONV_CH4_ETAS, t of CONV_CH4_THETAS), as chapter4.mk makes them
#     chapter5/<scale>/loose/flow_<d>.h5   the loose sample's flow (chapter5.mk, d of CONV_LOOSE_DIRECTIONS)
#     chapter3/<scale>/...       sample_e<e>.h5, states/e<e>_strain0.h5 (the isotropic state), chains/,
#                                porenet/ of it (chapter3.mk; the triaxial test stops at CONV_CH3_AXIAL_STRAIN)
#     time_<experiment>.tsv      the experiment's wall time: seconds of its sub-make, files it made
#   report.html, ledger.json, figures/   each headline number against N (and F_unb), the thesis value as a
#                                line, per-rung values, wall times and a verdict (pipelines/report/convergence.py);
#                                the recorded thesis-scale runs of pipelines/convergence/thesis_rung.tsv beside them
#
# The ladder is declared in the scale file (CONV_* below). A rung's count,
# draw and tolerance are in its directory's name, so a changed ladder adds or
# drops rungs and leaves the others alone; within a rung the chapter's stamps
# (.params/) rerun what a changed parameter touches, as in the chapters.

include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

# The ladder (a scale file sets them; empty: no such rung):
#   CONV_COUNTS         N of the rungs (the count of every chapter's sample)
#   CONV_DRAWS          draws k at the rungs of CONV_DRAWN_COUNTS (seed = CHn_SEED + k); other rungs: draw 0
#   CONV_FUNBS          chapter 4's tolerance ladder (CH4_SAMPLE/TRIAX/STABILIZE/PROBE_FUNB = F) at
#                       N = CONV_FUNB_COUNT, draw 0
#   CONV_EXPERIMENTS    of ch4 (sample, triaxial peak, delayed strain, W2n), loose (5.1: the flow-induced
#                       collapse; needs ch4), ch3 (void ratios, chained fraction, constriction mode, isotropic)
#   CONV_FUNB_EXPERIMENTS  the experiments of the tolerance rungs
#   CONV_CH4_ETAS, CONV_CH4_THETAS  chapter 4's states and probe directions (CH4_ETAS of the rungs)
#   CONV_LOOSE_DIRECTIONS  the flow directions of 5.1 (CH5_LOOSE_DIRECTIONS of the rungs)
#   CONV_CH3_AXIAL_STRAIN  the end of chapter 3's triaxial test in the rungs: the isotropic state
#                       (eps_zz = 0) is saved before the axial stage, whatever its length
CONV_COUNTS ?=
CONV_DRAWS ?= 0
CONV_DRAWN_COUNTS ?=
CONV_FUNBS ?=
CONV_FUNB_COUNT ?=
CONV_EXPERIMENTS ?= ch4 loose ch3
CONV_FUNB_EXPERIMENTS ?= ch4
CONV_CH4_ETAS ?= 0.35 0.45
CONV_CH4_THETAS ?= 210.5
CONV_LOOSE_DIRECTIONS ?= z
CONV_CH3_AXIAL_STRAIN ?= 0.005

CONV_DIR := $(OUT_ROOT)/convergence/$(SCALE)
CONV_THESIS_RUNG := pipelines/convergence/thesis_rung.tsv

ifneq ($(filter-out ch4 loose ch3,$(CONV_EXPERIMENTS) $(CONV_FUNB_EXPERIMENTS)),)
  $(error CONV_EXPERIMENTS, CONV_FUNB_EXPERIMENTS: $(filter-out ch4 loose ch3,$(CONV_EXPERIMENTS) $(CONV_FUNB_EXPERIMENTS)) not of ch4 loose ch3)
endif
ifneq ($(and $(filter loose,$(CONV_EXPERIMENTS)),$(filter-out $(CONV_CH4_ETAS),$(CH5_LOOSE_ETA))),)
  $(error CONV_CH4_ETAS = $(CONV_CH4_ETAS) must hold CH5_LOOSE_ETA = $(CH5_LOOSE_ETA): the loose sample's state)
endif

# Rungs, largest first (make -j starts the longest first): n<N>_s<k>[_f<F>].
conv_draws = $(if $(filter $(1),$(CONV_DRAWN_COUNTS)),$(CONV_DRAWS),0)
CONV_N_RUNGS := $(foreach n,$(shell printf '%s\n' $(CONV_COUNTS) | sort -gr),$(foreach k,$(call conv_draws,$(n)),n$(n)_s$(k)))
# a tolerance that is every one of chapter 4's at this scale is the rung n<N>_s0 itself
conv_own_funb = $(and $(filter $(1),$(CH4_SAMPLE_FUNB)),$(filter $(1),$(CH4_TRIAX_FUNB)),$(filter $(1),$(CH4_STABILIZE_FUNB)),$(filter $(1),$(CH4_PROBE_FUNB)))
CONV_F_RUNGS := $(if $(CONV_FUNB_COUNT),$(foreach f,$(CONV_FUNBS),$(if $(call conv_own_funb,$(f)),,n$(CONV_FUNB_COUNT)_s0_f$(f))))
ifneq ($(and $(CONV_FUNBS),$(filter-out $(CONV_COUNTS),$(CONV_FUNB_COUNT))),)
  $(error CONV_FUNB_COUNT = $(CONV_FUNB_COUNT) must be one of CONV_COUNTS = $(CONV_COUNTS) (its rung is the scale's own tolerance))
endif
CONV_RUNGS := $(CONV_N_RUNGS) $(CONV_F_RUNGS)
# the words of a rung's name: N, k, F (empty without)
conv_n = $(patsubst n%,%,$(word 1,$(subst _, ,$(1))))
conv_k = $(patsubst s%,%,$(word 2,$(subst _, ,$(1))))
conv_f = $(patsubst f%,%,$(word 3,$(subst _, ,$(1))))
conv_experiments = $(if $(call conv_f,$(1)),$(CONV_FUNB_EXPERIMENTS),$(CONV_EXPERIMENTS))
conv_seed = $(shell echo $$(( $(1) + $(2) )))

# What a rung overrides: the count, the seed, the tolerances; the lists of
# states it runs (CH4_DYNAMIC_ETAS and CONES_ETAS must lie in CH4_ETAS).
conv_ch4_vars = CH4_COUNT=$(call conv_n,$(1)) CH4_SEED=$(call conv_seed,$(CH4_SEED),$(call conv_k,$(1))) \
  CH4_ETAS='$(CONV_CH4_ETAS)' CH4_DYNAMIC_ETAS= CONES_ETAS= \
  $(if $(call conv_f,$(1)),$(foreach v,SAMPLE TRIAX STABILIZE PROBE,CH4_$(v)_FUNB=$(call conv_f,$(1))))
conv_ch3_vars = CH3_COUNT=$(call conv_n,$(1)) CH3_SEED=$(call conv_seed,$(CH3_SEED),$(call conv_k,$(1))) \
  CH3_STRAINS=0 CH3_NETWORK_STRAINS=0 CH3_AXIAL_STRAIN=$(CONV_CH3_AXIAL_STRAIN)
conv_vars = $(call conv_ch4_vars,$(1)) $(call conv_ch3_vars,$(1))

# The files of each experiment in a rung directory R (CH4_DIR etc. of the sub-make).
conv_targets_ch4 = $(addprefix $(1)/chapter4/$(SCALE)/,sample.h5 triaxial.h5 \
  $(foreach e,$(CONV_CH4_ETAS),stable/eta$(e).h5 $(foreach t,$(CONV_CH4_THETAS),probe/eta$(e)/theta$(t).h5)))
conv_targets_loose = $(foreach d,$(CONV_LOOSE_DIRECTIONS),$(1)/chapter5/$(SCALE)/loose/flow_$(d).h5)
conv_targets_ch3 = $(addprefix $(1)/chapter3/$(SCALE)/,$(foreach e,$(CH3_VOID_RATIOS),sample_e$(e).h5 \
  chains/e$(e)_strain0.h5 porenet/e$(e)_strain0.h5))

# One experiment of one rung: its sub-make, always entered (it runs nothing
# when the rung is up to date); time_<x>.tsv is rewritten only when the
# sub-make made a file, with the seconds it took, so an up-to-date ladder
# redraws no report. (No tool records its wall time in its output.)
define conv_experiment
$(CONV_DIR)/$(1)/time_$(2).tsv: $(if $(filter loose,$(2)),$(CONV_DIR)/$(1)/time_ch4.tsv) FORCE | $(TOOL_BINS)
	@set -e; mkdir -p $$(@D); touch $$(@D)/.start_$(2); t0=$$$$(date +%s.%N); \
	$$(MAKE) --no-print-directory OUT_ROOT=$(CONV_DIR)/$(1) $(call conv_vars,$(1)) conv-files \
	  CONV_FILES="$(call conv_targets_$(2),$(CONV_DIR)/$(1))"; \
	t1=$$$$(date +%s.%N); made=$$$$(find $(call conv_targets_$(2),$(CONV_DIR)/$(1)) -newer $$(@D)/.start_$(2) | wc -l); \
	rm -f $$(@D)/.start_$(2); \
	if [ $$$$made -gt 0 ] || [ ! -f $$@ ]; then \
	  awk -v a=$$$$t0 -v b=$$$$t1 -v m=$$$$made -v n=$(words $(call conv_targets_$(2),x)) \
	    'BEGIN { printf "experiment\twall_s\tfiles_made\tfiles\n$(2)\t%.1f\t%d\t%d\n", b - a, m, n }' > $$@.tmp; \
	  mv $$@.tmp $$@; echo "convergence: $(1) $(2): $$$$made files in $$$$(cut -f2 $$@ | tail -1) s"; fi
endef
# (not in the rungs' own sub-makes, which make only CONV_FILES)
ifeq ($(CONV_FILES),)
$(foreach r,$(CONV_RUNGS),$(foreach x,$(call conv_experiments,$(r)),$(eval $(call conv_experiment,$(r),$(x)))))
endif

# the files of a rung's experiment (the sub-make's goal: no "is up to date" line per file)
.PHONY: conv-files
conv-files: $(CONV_FILES)
	@:

CONV_TIMES := $(foreach r,$(CONV_RUNGS),$(foreach x,$(call conv_experiments,$(r)),$(CONV_DIR)/$(r)/time_$(x).tsv))

# The ladder itself is a parameter of the report (a dropped rung redraws it),
# and so are the scale's own counts (a number has converged at the scale's N
# when it stopped moving at or below it).
CONV_OWN_CH4_COUNT := $(CH4_COUNT)
CONV_OWN_CH3_COUNT := $(CH3_COUNT)
CONV_P := CONV_OWN_CH4_COUNT CONV_OWN_CH3_COUNT CONV_COUNTS CONV_DRAWS CONV_DRAWN_COUNTS CONV_FUNBS CONV_FUNB_COUNT CONV_EXPERIMENTS CONV_FUNB_EXPERIMENTS \
  CONV_CH4_ETAS CONV_CH4_THETAS CONV_LOOSE_DIRECTIONS CONV_RUNGS
$(CONV_DIR)/report.html: $(CONV_TIMES) $(call params,$(CONV_DIR),$(CONV_P)) $(CONV_THESIS_RUNG) $(REPORT_PY) | deps
	@mkdir -p $(@D)
	$(PYTHON) pipelines/report/report.py --chapter convergence --scale $(SCALE) --dir $(@D)

.PHONY: convergence convergence-clean
convergence: $(CONV_DIR)/report.html
	@echo "convergence: open $(CONV_DIR)/report.html"

convergence-clean:
	rm -rf $(CONV_DIR)
