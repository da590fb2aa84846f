# make stability-map [SCALE=ci|demo|thesis] [RUN=...] [-j N]: the stability
# map of each sample along its triaxial path (pipelines/README.md, "Stability
# maps"): the cone search (cones.mk) at stress ratios of the path, and the
# stress ratio eta_c of the first cone bisected to STABMAP_TOLERANCE.
# make stability-map-<sample> for one sample. Per sample, under
# out/<chapter>/<scale>/stabmap/<sample>/:
#
#   map.h5, map.svg              the map (data-schema/stabmap-v1.schema): every eta
#                                visited with its verdict, cones, W2n min, probes and
#                                wall seconds; eta_c and its bracket
#   bisection/round<k>.txt       the eta of bisection round k (pipelines/stabmap.py
#                                next on the points before it; empty: done)
#   runs/triaxial_eta<v>.h5      a new state's triaxial run: from the sample with the
#                                chapter's arguments, --save-eta v, stopped past the
#                                first crossing of v (stabmap.py stop-strain)
#   states/triaxial_eta<v>.h5    the state it saved (.seconds: its wall time)
#   stable/eta<v>.h5             stabilize at the chapter's F_unb (.seconds likewise)
#   cones/eta<v>.h5, cones/eta<v>/  its cone search (cones.mk's cone_search)
#   probe/eta<v>/theta<t>.h5     its probes
#
# The starting points are the chapter's stabilized states with their cone
# searches (chapter 4: cones.mk's out/chapter4/<scale>/cones/eta<v>.h5; chapter
# 5: out/chapter5/<scale>/cones/eta<v>.h5 on the chapter's probes), reused as
# they are, and the scale's extra stress ratios (new states). Each bisection
# round's point is made by a sub-make (-j and RUN= apply); a rerun remakes
# nothing that is up to date and continues an interrupted bisection where it
# stopped (the rounds are a function of the points' files).
#
# Samples: loose (chapter 4's, CH4_ETAS reused and STABMAP_LOOSE_ETAS), graded
# (chapter 5.2's, CH5_ETAS reused and STABMAP_GRADED_ETAS up to 0.9), dense
# (chapter 3's densest sample along its triaxial path, STABMAP_DENSE_ETAS, all
# new: chapter 3 saves states by strain and stabilizes none; stabilized and
# probed as chapter 4's), and after_<run> (chapter 5.2's eroded samples,
# graded/after/<run>.h5: one point each, at the eta of its flow, since no
# triaxial path continues from an eroded state; pipelines/README.md says what
# it would take).

include $(dir $(lastword $(MAKEFILE_LIST)))common.mk
# (after cones.mk, whose cone_search it uses: the Makefile includes pipelines/*.mk in name order)

STABMAP_TOLERANCE ?= 0.01
STABMAP_MAX_ROUNDS ?= 8
# unstable: a cone (W2n < 0), or W2n min below STABMAP_MARGIN when it is positive
STABMAP_MARGIN ?= 0
STABMAP_LOOSE_ETAS ?=
STABMAP_GRADED_ETAS ?=
STABMAP_DENSE_ETAS ?=
STABMAP_SAMPLES ?= loose graded $(if $(STABMAP_DENSE_ETAS),dense)
STABMAP_PY := pipelines/stabmap.py
STABMAP_P := STABMAP_TOLERANCE STABMAP_MAX_ROUNDS STABMAP_MARGIN

# chapter 5's cone searches: on its stabilized states and its eroded samples,
# with its probes (the directional rules of chapter5.mk)
$(eval $(call cone_search,$(CH5_DIR)/cones,$(CH5_G)/stable,$(CH5_DIR)/probe/,$(CH5_DIR),$(CH5_PROBE_P),))
$(eval $(call cone_search,$(CH5_DIR)/cones/after,$(CH5_G)/after,$(CH5_DIR)/probe/after_,$(CH5_DIR),$(CH5_PROBE_P),))

# The samples: directory, sample file, the chapter's triaxial output (its
# history gives the stop strain), the triaxial arguments but strain and saves,
# their stamps, the stabilize tolerance's variable, probe arguments and stamps,
# the reused cone searches, the new stress ratios.
STABMAP_loose_DIR := $(CH4_DIR)/stabmap/loose
STABMAP_loose_SAMPLE := $(CH4_DIR)/sample.h5
STABMAP_loose_TRIAXIAL := $(CH4_DIR)/triaxial.h5
STABMAP_loose_TRIAX_ARGS = --confining $(CH4_CONFINING) --strain-rate $(CH4_STRAIN_RATE) --funb $(CH4_TRIAX_FUNB)
STABMAP_loose_TRIAX_P := CH4_CONFINING CH4_STRAIN_RATE CH4_TRIAX_FUNB
STABMAP_loose_FUNB := CH4_STABILIZE_FUNB
STABMAP_loose_PROBE_ARGS = $(CH4_PROBE_ARGS)
STABMAP_loose_PROBE_P := $(CH4_PROBE_P)
STABMAP_loose_REUSED := $(foreach e,$(CH4_ETAS),$(CONES_DIR)/eta$(e).h5)
STABMAP_loose_NEW := $(STABMAP_LOOSE_ETAS)

STABMAP_graded_DIR := $(CH5_DIR)/stabmap/graded
STABMAP_graded_SAMPLE := $(CH5_G)/sample.h5
STABMAP_graded_TRIAXIAL := $(CH5_G)/triaxial.h5
STABMAP_graded_TRIAX_ARGS = --confining $(CH5_CONFINING) --strain-rate $(CH5_STRAIN_RATE) --funb $(CH5_TRIAX_FUNB)
STABMAP_graded_TRIAX_P := CH5_CONFINING CH5_STRAIN_RATE CH5_TRIAX_FUNB
STABMAP_graded_FUNB := CH5_STABILIZE_FUNB
STABMAP_graded_PROBE_ARGS = $(CH5_PROBE_ARGS)
STABMAP_graded_PROBE_P := $(CH5_PROBE_P)
STABMAP_graded_REUSED := $(foreach e,$(CH5_ETAS),$(CH5_DIR)/cones/eta$(e).h5)
STABMAP_graded_NEW := $(STABMAP_GRADED_ETAS)

STABMAP_DENSE_E := $(lastword $(CH3_VOID_RATIOS))
STABMAP_dense_DIR := $(CH4_DIR)/stabmap/dense
STABMAP_dense_SAMPLE := $(CH3_DIR)/sample_e$(STABMAP_DENSE_E).h5
STABMAP_dense_TRIAXIAL := $(CH3_DIR)/triaxial_e$(STABMAP_DENSE_E).h5
STABMAP_dense_TRIAX_ARGS = --confining $(CH3_CONFINING) --strain-rate $(CH3_STRAIN_RATE) --funb $(CH3_TRIAX_FUNB)
STABMAP_dense_TRIAX_P := CH3_CONFINING CH3_STRAIN_RATE CH3_TRIAX_FUNB
STABMAP_dense_FUNB := CH4_STABILIZE_FUNB
STABMAP_dense_PROBE_ARGS = $(CH4_PROBE_ARGS)
STABMAP_dense_PROBE_P := $(CH4_PROBE_P)
STABMAP_dense_REUSED :=
STABMAP_dense_NEW := $(STABMAP_DENSE_ETAS)

# the eroded samples of chapter 5.2 (CH5_FLOWS): one reused point each
STABMAP_AFTER := $(if $(filter graded,$(STABMAP_SAMPLES)),$(foreach f,$(CH5_FLOWS),after_$(f)))
$(foreach f,$(CH5_FLOWS),$(eval STABMAP_after_$(f)_DIR := $(CH5_DIR)/stabmap/after_$(f)) \
  $(eval STABMAP_after_$(f)_REUSED := $(CH5_DIR)/cones/after/$(f).h5))

ifneq ($(filter-out loose graded dense,$(STABMAP_SAMPLES)),)
  $(error STABMAP_SAMPLES: $(filter-out loose graded dense,$(STABMAP_SAMPLES)) is not loose, graded or dense)
endif
ifneq ($(filter $(CH4_ETAS),$(STABMAP_LOOSE_ETAS))$(filter $(CH5_ETAS),$(STABMAP_GRADED_ETAS)),)
  $(error STABMAP_LOOSE_ETAS, STABMAP_GRADED_ETAS: $(filter $(CH4_ETAS),$(STABMAP_LOOSE_ETAS)) $(filter $(CH5_ETAS),$(STABMAP_GRADED_ETAS)) are the chapter's states already)
endif

stabmap_secs = awk -v a=$$$$t0 -v b=$$$$(date +%s.%N) 'BEGIN { printf "%.2f\n", b - a }'

# $(call stabmap_states,NAME): the rules of a new state of sample NAME (its
# cone search's probes: stabmap_probes).
define stabmap_states
$(STABMAP_$(1)_DIR)/states/triaxial_eta%.h5: $(STABMAP_$(1)_SAMPLE) $(call params,$(STABMAP_$(1)_DIR),$(STABMAP_$(1)_TRIAX_P)) | $(STABMAP_$(1)_TRIAXIAL) $(BINDIR)/triaxial
	@mkdir -p $$(@D) $(STABMAP_$(1)_DIR)/runs
	@set -e; s=$$$$($(PYTHON) $(STABMAP_PY) stop-strain $(STABMAP_$(1)_TRIAXIAL) --eta $$*); \
	c="$(call tool,triaxial) $(STABMAP_$(1)_SAMPLE) $(STABMAP_$(1)_TRIAX_ARGS) --axial-strain $$$$s --save-eta $$* \
	  --save-prefix $(STABMAP_$(1)_DIR)/states/triaxial $(DYN_FLAGS) -o $(STABMAP_$(1)_DIR)/runs/triaxial_eta$$*.h5"; \
	echo "$$$$c"; t0=$$$$(date +%s.%N); $$$$c; \
	[ -f $$@ ] || { echo "error: stabmap: $$@ not saved" >&2; exit 1; }; $(stabmap_secs) > $$(@:.h5=.seconds)
$(STABMAP_$(1)_DIR)/stable/eta%.h5: $(STABMAP_$(1)_DIR)/states/triaxial_eta%.h5 $(call params,$(STABMAP_$(1)_DIR),$(STABMAP_$(1)_FUNB)) | $(BINDIR)/stabilize
	@mkdir -p $$(@D)
	@set -e; c="$(call tool,stabilize) $$< --funb $($(STABMAP_$(1)_FUNB)) $(DYN_FLAGS) -o $$@"; \
	echo "$$$$c"; t0=$$$$(date +%s.%N); $$$$c; $(stabmap_secs) > $$(@:.h5=.seconds)
# (only pattern rules name them: not intermediates to delete)
.PRECIOUS: $(STABMAP_$(1)_DIR)/states/triaxial_eta%.h5 $(STABMAP_$(1)_DIR)/stable/eta%.h5
endef
# the stress ratios of sample $(1) that a sub-make visits (STABMAP_VISIT:
# words NAME/<v> or NAME/eta<v>)
stabmap_visited = $(foreach v,$(filter $(1)/%,$(STABMAP_VISIT)),$(patsubst eta%,%,$(patsubst $(1)/%,%,$(v))))
stabmap_probes = $(call directional,$(STABMAP_$(1)_DIR),eta$(2),$(STABMAP_$(1)_DIR)/stable/eta$(2).h5,$(STABMAP_$(1)_PROBE_ARGS),$(STABMAP_$(1)_PROBE_P),,)

# $(call stabmap_map,NAME): the map of sample NAME, its figure and its target.
# The bisection: stabmap.py next on the points so far writes round k's eta (or
# nothing), a sub-make makes that state's cone search, until the bracket is
# within STABMAP_TOLERANCE or STABMAP_MAX_ROUNDS rounds ran.
define stabmap_map
$(STABMAP_$(1)_DIR)/map.h5: $(STABMAP_$(1)_REUSED) $(foreach e,$(STABMAP_$(1)_NEW),$(STABMAP_$(1)_DIR)/cones/eta$(e).h5) $(STABMAP_PY) $(call params,$(STABMAP_$(1)_DIR),$(STABMAP_P))
	@$$(if $$(dry_run),echo "stabmap: $(1): the bisection's rounds (not run by make -n)"; exit 0;) \
	set -e; d=$(STABMAP_$(1)_DIR)/bisection; rm -rf $$$$d; mkdir -p $$$$d; lim=; k=1; \
	pts="$(foreach f,$(STABMAP_$(1)_REUSED),0$(comma)1$(comma)$(f)) $(foreach e,$(STABMAP_$(1)_NEW),0$(comma)0$(comma)$(STABMAP_$(1)_DIR)/cones/eta$(e).h5)"; \
	while :; do \
	  $(PYTHON) $(STABMAP_PY) next --tolerance $(STABMAP_TOLERANCE) --margin $(STABMAP_MARGIN) $$$$pts -o $$$$d/round$$$$k.txt; \
	  [ -s $$$$d/round$$$$k.txt ] || break; \
	  if [ $$$$k -gt $(STABMAP_MAX_ROUNDS) ]; then echo "stabmap: $(1): stopped after $(STABMAP_MAX_ROUNDS) rounds (STABMAP_MAX_ROUNDS)"; lim=--round-limit; break; fi; \
	  e=$$$$(cat $$$$d/round$$$$k.txt); echo "stabmap: $(1) round $$$$k: eta $$$$e"; \
	  $$(MAKE) --no-print-directory stabmap-point STABMAP_POINT=$(STABMAP_$(1)_DIR)/cones/eta$$$$e.h5 STABMAP_VISIT=$(1)/$$$$e; \
	  pts="$$$$pts $$$$k,0,$(STABMAP_$(1)_DIR)/cones/eta$$$$e.h5"; k=$$$$((k + 1)); \
	done; \
	$(PYTHON) $(STABMAP_PY) collect --sample $(1) --tolerance $(STABMAP_TOLERANCE) --margin $(STABMAP_MARGIN) $$$$lim $$$$pts -o $$@
$(STABMAP_$(1)_DIR)/map.svg: $(STABMAP_$(1)_DIR)/map.h5 $(STABMAP_PY) $(REPORT_PY)
	$(PYTHON) $(STABMAP_PY) plot $$< -o $$@
.PHONY: stability-map-$(1)
stability-map-$(1): $(STABMAP_$(1)_DIR)/map.svg
	@echo "stability-map: $$<"
endef

$(foreach s,$(STABMAP_SAMPLES),$(eval $(call stabmap_states,$(s))) \
  $(eval $(call cone_search,$(STABMAP_$(s)_DIR)/cones,$(STABMAP_$(s)_DIR)/stable,$(STABMAP_$(s)_DIR)/probe/,$(STABMAP_$(s)_DIR),$(STABMAP_$(s)_PROBE_P),STABMAP_VISIT=$(s)/$$*)) \
  $(foreach e,$(sort $(STABMAP_$(s)_NEW) $(call stabmap_visited,$(s))),$(eval $(call stabmap_probes,$(s),$(e)))) \
  $(eval $(call stabmap_map,$(s))))
$(foreach s,$(STABMAP_AFTER),$(eval $(call stabmap_map,$(s))))

.PHONY: stabmap-point
stabmap-point: $(STABMAP_POINT)
	@:

STABMAP_MAPS := $(foreach s,$(STABMAP_SAMPLES) $(STABMAP_AFTER),$(STABMAP_$(s)_DIR)/map.h5)
# the chapter reports draw them beside Fig. 4.3 (chapter 4: loose, dense;
# chapter 5: graded and the eroded samples)
$(CH4_DIR)/report.html: $(foreach s,$(filter loose dense,$(STABMAP_SAMPLES)),$(STABMAP_$(s)_DIR)/map.h5)
$(CH5_DIR)/report.html: $(foreach s,$(filter graded,$(STABMAP_SAMPLES)) $(STABMAP_AFTER),$(STABMAP_$(s)_DIR)/map.h5)

.PHONY: stability-map stability-map-clean
stability-map: $(STABMAP_MAPS:.h5=.svg)
	@for f in $(STABMAP_MAPS); do echo "stability-map: $$f"; done

stability-map-clean:
	rm -rf $(foreach s,$(STABMAP_SAMPLES) $(STABMAP_AFTER),$(STABMAP_$(s)_DIR))
