# make cones [SCALE=ci|demo|thesis] [RUN=...] [-j N]: the instability cones of
# the chapter 4 stable states located by probe rounds (lib/README.md, "Cone
# search") instead of a fixed fan, written under out/chapter4/<scale>/cones/:
#
#   eta<v>/round<k>.txt      the directions of round k (round0: the coarse fan;
#                            round k+1 from w2env --next-directions on rounds 0..k)
#   eta<v>/envelope<k>.h5    w2env over the probes of rounds 0..k
#   eta<v>.h5                the last envelope: cones with their brackets
#                            (/cones/start_bracket, ...), every probe, the
#                            probe count, the round (/@search_round, /@search_done)
#   eta<v>/rounds.tsv        per round: directions, probes made, wall seconds
#   out/cones/<scale>/report.html  the search against chapter 4's fixed fan
#
# The probes are chapter 4's (probe/eta<v>/theta<t>.h5, the same probe
# arguments), so a direction both fans share is probed once. Each round's
# probes are made by a sub-make of this Makefile (the jobserver: -j and RUN=
# apply); the loop ends when the next round's file is empty or after
# CONES_MAX_ROUNDS rounds (then /@search_done = 0 in eta<v>.h5).

include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

# States (of CH4_ETAS), round 0, and the search's options (w2env
# --edge-tolerance, --margin); a scale file may set any of them.
CONES_ETAS ?= $(CH4_ETAS)
CONES_COARSE ?= 12
CONES_OFFSET ?= 0.5
CONES_TOLERANCE ?= 1
CONES_MARGIN ?= 0.05
CONES_MAX_ROUNDS ?= 8

ifneq ($(filter-out $(CH4_ETAS),$(CONES_ETAS)),)
  $(error CONES_ETAS: $(filter-out $(CH4_ETAS),$(CONES_ETAS)) not in CH4_ETAS = $(CH4_ETAS))
endif

CONES_DIR := $(CH4_DIR)/cones
# round 0: CONES_COARSE directions 360/CONES_COARSE apart from CONES_OFFSET, as %g
CONES_FAN = $(shell awk 'BEGIN { n = $(CONES_COARSE); for (k = 0; k < n; k++) { t = $(CONES_OFFSET) + 360 * k / n; \
  t -= 360 * int(t / 360); if (t < 0) t += 360; printf "%g\n", t } }' | sort -g)

# The search of one state: rounds until w2env asks for nothing more. Every
# round rewrites its files; the probes stay (up to date on a rerun). Each
# round's wall time goes to <search>/rounds.tsv: round, directions, probes made
# (newer than the round's start), seconds of the probes' sub-make and of
# w2env (no tool records its wall time in its output).
# $(call cone_search,SEARCH_DIR,STATE_DIR,PROBE_PREFIX,PARAM_DIR,PARAM_VARS,SUB_MAKE_ARGS)
#   SEARCH_DIR/<name>.h5 from the state STATE_DIR/<name>.h5 with the probes
#   PROBE_PREFIX<name>/theta<t>.h5, which a rule of the sub-make must make
#   (SUB_MAKE_ARGS: variables it needs for that, with $$* for <name>);
#   PARAM_VARS: the probe parameters (stamps in PARAM_DIR).
# (the command is echoed as make echoes a recipe's)
CONES_W2ENV = $(call tool,w2env) $$files --next-directions $$d/round$$((k + 1)).txt --search-round $$k \
  --edge-tolerance $(CONES_TOLERANCE) --margin $(CONES_MARGIN) -o $$d/envelope$$k.h5
define cone_search
$(1)/%.h5: $(2)/%.h5 $(call params,$(4),$(5) $(CONES_SEARCH_P)) | $(BINDIR)/probe $(BINDIR)/w2env
	@$$(if $$(dry_run),echo "cones: $$*: the search's probe rounds from $$< (not run by make -n)"; exit 0;) \
	set -e; d=$(1)/$$*; rm -rf $$$$d; mkdir -p $$$$d; \
	printf '%s\n' $$(CONES_FAN) > $$$$d/round0.txt; all=; k=0; last=; \
	printf 'round\tdirections\tprobes_made\tprobe_s\tw2env_s\n' > $$$$d/rounds.tsv; \
	while [ -s $$$$d/round$$$$k.txt ]; do \
	  if [ $$$$k -ge $(CONES_MAX_ROUNDS) ]; then echo "cones: $$*: stopped after $(CONES_MAX_ROUNDS) rounds (CONES_MAX_ROUNDS)"; break; fi; \
	  all="$$$$all $$$$(cat $$$$d/round$$$$k.txt)"; \
	  files=$$$$(for t in $$$$all; do printf '%s ' $(3)$$*/theta$$$$t.h5; done); \
	  echo "cones: $$* round $$$$k: $$$$(wc -l < $$$$d/round$$$$k.txt) directions"; \
	  touch $$$$d/.round_start; t0=$$$$(date +%s.%N); \
	  $$(MAKE) --no-print-directory cones-probes CONES_PROBES="$$$$files" $(6); \
	  t1=$$$$(date +%s.%N); made=$$$$(find $$$$files -newer $$$$d/.round_start | wc -l); \
	  echo "$$(CONES_W2ENV)"; $$(CONES_W2ENV); \
	  t2=$$$$(date +%s.%N); \
	  awk -v k=$$$$k -v n=$$$$(wc -l < $$$$d/round$$$$k.txt) -v m=$$$$made -v a=$$$$t0 -v b=$$$$t1 -v c=$$$$t2 \
	    'BEGIN { printf "%d\t%d\t%d\t%.2f\t%.2f\n", k, n, m, b - a, c - b }' >> $$$$d/rounds.tsv; \
	  last=$$$$d/envelope$$$$k.h5; k=$$$$((k + 1)); \
	done; rm -f $$$$d/.round_start; \
	[ -n "$$$$last" ] || { echo "error: cones: $$*: no round ran (CONES_MAX_ROUNDS = $(CONES_MAX_ROUNDS))" >&2; exit 1; }; \
	cp $$$$last $$@.tmp && mv $$@.tmp $$@
endef
CONES_SEARCH_P := CONES_COARSE CONES_OFFSET CONES_TOLERANCE CONES_MARGIN CONES_MAX_ROUNDS
$(eval $(call cone_search,$(CONES_DIR),$(CH4_DIR)/stable,$(CH4_DIR)/probe/,$(CH4_DIR),$(CH4_PROBE_P),))

# the probes of a round (the sub-make's goal: no "is up to date" line per probe)
.PHONY: cones-probes
cones-probes: $(CONES_PROBES)
	@:

CONES_RESULTS := $(foreach e,$(CONES_ETAS),$(CONES_DIR)/eta$(e).h5)

# The report (pipelines/report/cones.py): per state the search's probes by
# round beside chapter 4's fixed fan (CH4_THETAS, envelope/eta<v>.h5), the
# cones of both, probe counts and the rounds' wall times, written under
# out/cones/<scale>/ (report.html, ledger.json, figures/).
CONES_REPORT_DIR := $(OUT_ROOT)/cones/$(SCALE)
CONES_FIXED := $(foreach e,$(CONES_ETAS),$(CH4_DIR)/envelope/eta$(e).h5)
$(CONES_REPORT_DIR)/report.html: $(CONES_RESULTS) $(CONES_FIXED) $(call params,$(CH4_DIR),CONES_ETAS) $(REPORT_PY) | deps
	@mkdir -p $(@D)
	$(PYTHON) pipelines/report/report.py --chapter cones --scale $(SCALE) --dir $(@D) --inputs $(CH4_DIR)

.PHONY: cones cones-clean
cones: $(CONES_REPORT_DIR)/report.html
	@for f in $(CONES_RESULTS); do echo "cones: $$f"; done
	@echo "cones: open $(CONES_REPORT_DIR)/report.html"

cones-clean:
	rm -rf $(CONES_DIR) $(CONES_REPORT_DIR)
