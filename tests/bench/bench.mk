# Performance benchmark: DEM cost per particle-step on a 10,000-sphere packing.
#
#   make bench          our engine, 1 thread and all processors -> out/bench/<packing>-dem-bench.txt
#   make bench-yade     the same problem in YADE (yade -j1), ratio against our 1-thread figure
#   make bench-lammps   the same problem in LAMMPS (pair gran/hooke/history), if installed
#   make bench-shared   `bench` beside a process that keeps one core busy
#   make bench-timeline one and all threads alternating for 60 s
#
# Variables: BENCH_STEPS (timed steps, default 2000), BENCH_WARMUP (default 500),
# BENCH_THREADS (second thread count, default: all processors), YADE, LAMMPS, BENCH_PYTHON.
# Use the release build (the default BUILD); other machines' jobs on the same
# cores distort the timings.

BENCH_DIR := out/bench
BENCH_PACKING ?= $(BENCH_DIR)/packing-10k.h5
BENCH_STEPS ?= 2000
BENCH_WARMUP ?= 500
BENCH_THREADS ?= 0
BENCH_BIN := $(OBJDIR)/bench/dem-bench
# Results per packing: out/bench/<packing>-{dem,yade,lammps}-bench.txt
BENCH_TAG := $(BENCH_DIR)/$(basename $(notdir $(BENCH_PACKING)))
BENCH_OBJ := $(OBJDIR)/tests/bench/dem_bench.o
YADE ?= yade
# Needs h5py and numpy: the Debian python3-h5py of `make deps` lives in /usr/bin/python3.
BENCH_PYTHON ?= $(firstword $(wildcard /usr/bin/python3) python3)
LAMMPS ?= $(firstword $(shell command -v lmp lmp_serial lmp_stable 2>/dev/null))
# The recipe of a LAMMPS target when there is none.
LAMMPS_MISSING = @echo "$@: no LAMMPS executable (lmp) found. Install it (Debian 12: apt-get install -y lammps)"; \
  echo "or pass LAMMPS=/path/to/lmp; skipping."

.PHONY: bench bench-yade bench-lammps bench-shared bench-timeline

# The packing is a cache: built once, and not rebuilt when gen-sample changes
# (order-only prerequisite). Delete the file to regenerate it.
$(BENCH_DIR)/packing-10k.h5: | $(BINDIR)/gen-sample
	@mkdir -p $(@D)
	$(BINDIR)/gen-sample --count 10000 --radius-ratio 3.5 --stress 20e3 --funb 1e-3 --seed 1 --quiet -o $@

# A dense packing (frictionless radius expansion, about 6 contacts per
# particle) like the one LAMMPS was measured on: run any benchmark on it with
#   make bench bench-yade bench-lammps BENCH_PACKING=out/bench/dense-11k.h5
$(BENCH_DIR)/dense-11k.h5: | $(BINDIR)/gen-sample
	@mkdir -p $(@D)
	$(BINDIR)/gen-sample --count 11000 --radius-ratio 3.5 --friction 0 --stress 20e3 --funb 1e-3 --seed 2 --quiet -o $@

$(BENCH_OBJ): CPPFLAGS += -DLAB_BENCH_BUILD='"$(BUILD)"'

$(BENCH_BIN): $(BENCH_OBJ) $(OBJDIR)/liblab.a
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) $^ $(LDLIBS) -o $@

BENCH_RUN = $(BENCH_BIN) $(BENCH_PACKING) --steps $(BENCH_STEPS) --warmup $(BENCH_WARMUP) \
  --threads $(BENCH_THREADS) --out $(BENCH_TAG)-dem-bench.txt
bench: $(BENCH_BIN) $(BENCH_PACKING)
	$(BENCH_RUN)

# The same beside another process that keeps one core busy (a shell loop):
# fixed thread counts against the tools' default (N-auto), three runs each
# -> out/bench/<packing>-shared-bench.txt
bench-shared: $(BENCH_BIN) $(BENCH_PACKING)
	@sh -c 'while :; do :; done' & busy=$$!; trap "kill $$busy" EXIT; \
	$(BENCH_BIN) $(BENCH_PACKING) --steps $(BENCH_STEPS) --warmup $(BENCH_WARMUP) --threads $(BENCH_THREADS) \
	  --repeat 3 --out $(BENCH_TAG)-shared-bench.txt

# 60 s of blocks of 500 steps alternating one and all threads: whether the
# machine's two-thread speed-up changes in time (tests/bench/README.md,
# "Sharing the cores")
bench-timeline: $(BENCH_BIN) $(BENCH_PACKING)
	$(BENCH_BIN) $(BENCH_PACKING) --warmup $(BENCH_WARMUP) --threads $(BENCH_THREADS) --timeline 60 \
	  | tee $(BENCH_TAG)-timeline.txt

# The comparisons need our 1-thread figure: made by `bench` only when missing.
$(BENCH_TAG)-dem-bench.txt: | $(BENCH_BIN) $(BENCH_PACKING)
	$(BENCH_RUN)

# yade: -n no GUI, -x exit when the script ends, -j1 one OpenMP thread.
ifeq ($(shell command -v $(YADE) 2>/dev/null),)
bench-yade:
	@echo "bench-yade: '$(YADE)' not found. Install YADE (Debian 12: apt-get install -y yade)"
	@echo "or pass YADE=/path/to/yade; skipping."
else
bench-yade: $(BENCH_PACKING) | $(BENCH_TAG)-dem-bench.txt
	$(YADE) -j1 -n -x tests/bench/yade_bench.py $(BENCH_PACKING) --steps $(BENCH_STEPS) \
	  --warmup $(BENCH_WARMUP) --ours $(BENCH_TAG)-dem-bench.txt --out $(BENCH_TAG)-yade-bench.txt
endif

ifeq ($(LAMMPS),)
bench-lammps:
	$(LAMMPS_MISSING)
else
bench-lammps: $(BENCH_PACKING) | $(BENCH_TAG)-dem-bench.txt
	$(BENCH_PYTHON) tests/bench/lammps_bench.py $(BENCH_PACKING) --lmp $(LAMMPS) --steps $(BENCH_STEPS) \
	  --warmup $(BENCH_WARMUP) --ours $(BENCH_TAG)-dem-bench.txt --out $(BENCH_TAG)-lammps-bench.txt
endif

-include $(BENCH_OBJ:.o=.d)
