# Cost curves against the number of particles: `make bench-scale`.
#
#   make bench-scale   -> out/bench-scale/scale.txt (one line per packing and
#                         measure), scale-table.md and scale.svg
#
# Packings: a jammed 2,000-sphere packing (gen-sample at 20 kPa, F_unb < 1e-3)
# of each kind, loose (r_max = 3.5 r_min) and widely graded (r_max = 10 r_min),
# mirror-tiled n x n x n for n = 2, 3, 5, 8 (16k, 54k, 250k and 1.02M spheres),
# renumbered in Morton order and relaxed SCALE_RELAX steps with the walls
# fixed (tests/bench/scale_pack.cpp): a cost benchmark's packing, far cheaper
# than a radius expansion of a million spheres. Each packing is built once
# and kept (delete the file to rebuild it).
#
# On each packing (tests/bench/scale_bench.cpp): DEM steps at 1 and 2 threads
# (us per particle-step, pair-list refresh share, resident memory per
# particle), the state file written and read, porenet's triangulation, pores
# and constrictions, and the PFV flow (triangulation, assembly, CHOLMOD
# analysis and factorization, one solve, one coupled step). The flow runs at a
# size only while its peak memory and its analysis + factorization time,
# predicted by power laws through the two sizes below it, fit SCALE_FLOW_GB
# and SCALE_FLOW_S seconds; otherwise a line says why it was skipped.
#
# Two gap-graded kinds are built from the studies' PSD tables instead, from
# a base of SCALE_PSD_COUNT spheres (a 2,000-sphere sample of them holds
# a few dozen coarse grains): `outlook` (pipelines/scales/psd-outlook.txt,
# the outlook's gap-graded soil) and `ch5psd` (psd-chapter5.txt, chapter
# 5.2's widely graded one), tiled SCALE_PSD_TILES times (default "1 2 3":
# 10,000, 80,000 and 270,000 spheres). The base's gen-sample wall time and
# steps, and a stabilize of it at 20 kPa to F_unb 1e-4, are recorded as
# measure=prepare and measure=stabilize lines of scale.txt.
#
# Variables: SCALE_TILES (default "1 2 3 5 8"; SCALE_QUICK=1: "1 2 3"),
# SCALE_KINDS (default "loose graded outlook ch5psd"), SCALE_RELAX (default 200),
# SCALE_THREADS (default "1,2"), SCALE_FLOW_GB (default 16), SCALE_FLOW_S
# (default 600), SCALE_DIR.
# The machine's load (uptime) is recorded with every line: timings taken on a
# shared machine are noisy.
#
#   make bench-scale-lammps -> out/bench-scale/lammps.txt: LAMMPS (pair
#                         gran/hooke/history, one rank, tests/bench/lammps_bench.py)
#                         on the same packings, 2e8 / N steps (50-2000) after 20,
#                         and the table of scale-table.md beside ours (if installed:
#                         apt-get install lammps)

SCALE_DIR ?= out/bench-scale
ifeq ($(SCALE_QUICK),1)
SCALE_TILES ?= 1 2 3
else
SCALE_TILES ?= 1 2 3 5 8
endif
SCALE_KINDS ?= loose graded outlook ch5psd
SCALE_PSD_COUNT ?= 10000
SCALE_PSD_TILES ?= 1 2 3
SCALE_PSD_outlook := pipelines/scales/psd-outlook.txt
SCALE_PSD_ch5psd := pipelines/scales/psd-chapter5.txt
# the tiles of a kind: the PSD kinds their own
scale_tiles = $(if $(SCALE_PSD_$(1)),$(SCALE_PSD_TILES),$(SCALE_TILES))
SCALE_RELAX ?= 200
SCALE_THREADS ?= 1,2
SCALE_FLOW_GB ?= 16
SCALE_FLOW_S ?= 600
SCALE_PACK_BIN := $(OBJDIR)/bench/scale-pack
SCALE_BENCH_BIN := $(OBJDIR)/bench/scale-bench
SCALE_OBJ := $(OBJDIR)/tests/bench/scale_pack.o $(OBJDIR)/tests/bench/scale_bench.o
SCALE_BASE_COUNT := 2000
SCALE_RADIUS_RATIO_loose := 3.5
SCALE_RADIUS_RATIO_graded := 10

.PHONY: bench-scale bench-scale-lammps
SCALE_LAMMPS := $(SCALE_DIR)/lammps.txt
SCALE_TABLE = $(BENCH_PYTHON) tests/bench/scale_table.py $(SCALE_DIR)/scale.txt --table $(SCALE_DIR)/scale-table.md \
  --plot $(SCALE_DIR)/scale.svg $$([ -f $(SCALE_LAMMPS) ] && echo --lammps $(SCALE_LAMMPS))

$(SCALE_PACK_BIN): $(OBJDIR)/tests/bench/scale_pack.o $(OBJDIR)/liblab.a
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) $^ $(LDLIBS) -o $@

$(SCALE_BENCH_BIN): $(OBJDIR)/tests/bench/scale_bench.o $(OBJDIR)/liblab.a
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) $^ $(LDLIBS) -o $@

# The base packings (a cache: not rebuilt when gen-sample changes).
$(SCALE_DIR)/loose-t1.h5 $(SCALE_DIR)/graded-t1.h5: $(SCALE_DIR)/%-t1.h5: | $(BINDIR)/gen-sample
	@mkdir -p $(@D)
	$(BINDIR)/gen-sample --count $(SCALE_BASE_COUNT) --radius-ratio $(SCALE_RADIUS_RATIO_$*) --stress 20e3 --funb 1e-3 --seed 1 \
	  --threads 1 --quiet -o $@

# The gap-graded bases: gen-sample timed (measure=prepare), then stabilize
# to F_unb 1e-4 at 20 kPa timed (measure=stabilize), lines kept beside the
# base for bench-scale's table.
$(SCALE_DIR)/outlook-t1.h5 $(SCALE_DIR)/ch5psd-t1.h5: $(SCALE_DIR)/%-t1.h5: | $(BINDIR)/gen-sample $(BINDIR)/stabilize
	@mkdir -p $(@D)
	@set -e; n=$(SCALE_PSD_COUNT); base=$(@:.h5=); rm -f $$base-gen.* $$base-stab.*; \
	/usr/bin/time -f "%e %U" -o $$base-gen.time $(BINDIR)/gen-sample --count $$n --psd $(SCALE_PSD_$*) \
	  --stress 20e3 --funb 1.5e-2 --seed 3 --threads 1 --quiet -o $$base-gen.h5; \
	/usr/bin/time -f "%e %U" -o $$base-stab.time $(BINDIR)/stabilize $$base-gen.h5 --eta 0 --confining 20e3 --funb 1e-4 \
	  --threads 1 --quiet -o $$base-stab.h5; \
	steps() { h5dump -a /run/run_steps $$1 | sed -n 's/.*(0): *\([0-9]*\).*/\1/p' | head -n1; }; \
	echo "label=$* n=$$n measure=prepare threads=1 wall_s=$$(cut -d' ' -f1 $$base-gen.time) steps=$$(steps $$base-gen.h5)" > $$base.cost; \
	echo "label=$* n=$$n measure=stabilize threads=1 wall_s=$$(cut -d' ' -f1 $$base-stab.time) steps=$$(steps $$base-stab.h5)" >> $$base.cost; \
	mv $$base-stab.h5 $@; mv $$base-stab.xmf $(@:.h5=.xmf); rm -f $$base-gen.* $$base-stab.time

# Tilings of the base packing: <kind>-t<n>.h5.
$(SCALE_DIR)/loose-t%.h5: | $(SCALE_DIR)/loose-t1.h5 $(SCALE_PACK_BIN)
	$(SCALE_PACK_BIN) $(SCALE_DIR)/loose-t1.h5 --tile $* --relax $(SCALE_RELAX) -o $@
$(SCALE_DIR)/graded-t%.h5: | $(SCALE_DIR)/graded-t1.h5 $(SCALE_PACK_BIN)
	$(SCALE_PACK_BIN) $(SCALE_DIR)/graded-t1.h5 --tile $* --relax $(SCALE_RELAX) -o $@
$(SCALE_DIR)/outlook-t%.h5: | $(SCALE_DIR)/outlook-t1.h5 $(SCALE_PACK_BIN)
	$(SCALE_PACK_BIN) $(SCALE_DIR)/outlook-t1.h5 --tile $* --relax $(SCALE_RELAX) -o $@
$(SCALE_DIR)/ch5psd-t%.h5: | $(SCALE_DIR)/ch5psd-t1.h5 $(SCALE_PACK_BIN)
	$(SCALE_PACK_BIN) $(SCALE_DIR)/ch5psd-t1.h5 --tile $* --relax $(SCALE_RELAX) -o $@

SCALE_RUNS := $(foreach k,$(SCALE_KINDS),$(foreach t,$(call scale_tiles,$(k)),$(k)-t$(t)))
SCALE_PACKINGS := $(foreach r,$(SCALE_RUNS),$(SCALE_DIR)/$(r).h5)

# One process per packing and measure, so that the resident memory of each
# measure is its own. The DEM, state file and porenet measures run on every
# packing; the flow on the loose ones while scale_table.py predicts it fits.
bench-scale: $(SCALE_BENCH_BIN) $(SCALE_PACKINGS)
	@mkdir -p $(SCALE_DIR)
	@out=$(SCALE_DIR)/scale.txt; rm -f $$out; \
	echo "# make bench-scale $$(git describe --always --dirty 2>/dev/null) $$(date -u +%FT%TZ) $$(nproc) processors" > $$out; \
	for kt in $(SCALE_RUNS); do k=$${kt%-t*}; t=$${kt##*-t}; f=$(SCALE_DIR)/$$kt.h5; \
	  [ ! -f $(SCALE_DIR)/$$kt.cost ] || cat $(SCALE_DIR)/$$kt.cost >> $$out; \
	  for m in dem io porenet; do \
	    echo "load=$$(cut -d' ' -f1 /proc/loadavg) $$(date -u +%T) $$k t$$t --$$m" >&2; \
	    $(SCALE_BENCH_BIN) $$f --label $$k --$$m --threads $(SCALE_THREADS) --out $$out.tmp >/dev/null || exit 1; \
	    echo "$$(tail -n1 $$out.tmp) load=$$(cut -d' ' -f1 /proc/loadavg) measure=$$m" >> $$out; \
	  done; \
	  if [ $$k = loose ]; then \
	    if why=$$($(BENCH_PYTHON) tests/bench/scale_table.py --fits $$f --results $$out --budget-gb $(SCALE_FLOW_GB) --budget-s $(SCALE_FLOW_S)); then \
	      echo "load=$$(cut -d' ' -f1 /proc/loadavg) $$(date -u +%T) $$k t$$t --flow" >&2; \
	      $(SCALE_BENCH_BIN) $$f --label $$k --flow --threads $(SCALE_THREADS) --out $$out.tmp >/dev/null || exit 1; \
	      echo "$$(tail -n1 $$out.tmp) load=$$(cut -d' ' -f1 /proc/loadavg) measure=flow" >> $$out; \
	    else echo "# flow skipped on $$f: $$why" | tee -a $$out; fi; \
	  fi; \
	done; rm -f $$out.tmp; \
	$(SCALE_TABLE)

ifeq ($(LAMMPS),)
bench-scale-lammps:
	$(LAMMPS_MISSING)
else
bench-scale-lammps: $(SCALE_PACKINGS)
	@out=$(SCALE_LAMMPS); rm -f $$out; \
	echo "# make bench-scale-lammps $$(git describe --always --dirty 2>/dev/null) $$(date -u +%FT%TZ) LAMMPS $$($(LAMMPS) -h | sed -n 's/^Large-scale Atomic.Molecular Massively Parallel Simulator - //p' | head -n1)" > $$out; \
	for kt in $(SCALE_RUNS); do k=$${kt%-t*}; t=$${kt##*-t}; f=$(SCALE_DIR)/$$kt.h5; \
	  n=$$(h5dump -H -d /particles/radius $$f | sed -n 's/.*DATASPACE  SIMPLE { ( \([0-9]*\) ).*/\1/p' | head -n1); \
	  steps=$$((200000000 / n)); \
	  steps=$$((steps < 50 ? 50 : steps > 2000 ? 2000 : steps)); \
	  echo "load=$$(cut -d' ' -f1 /proc/loadavg) $$(date -u +%T) $$k t$$t lammps, $$steps steps" >&2; \
	  $(BENCH_PYTHON) tests/bench/lammps_bench.py $$f --lmp $(LAMMPS) --steps $$steps --warmup 20 \
	    --label $$k --append-line $$out >/dev/null || exit 1; \
	done; \
	if [ -f $(SCALE_DIR)/scale.txt ]; then $(SCALE_TABLE); fi
endif

-include $(SCALE_OBJ:.o=.d)
