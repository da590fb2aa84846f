# make demo: the main job at a small scale (about 2,000 spheres, a few minutes
# on 2 cores): gen-sample -> triaxial (3 % axial strain, states saved at two
# stress ratios) -> stabilize. The mean radius of 4.5 mm puts r_min at 2 mm
# and the time step at 3.5e-6 s.
# DEMO_FUNB relaxes the thesis' F_unb < 1e-5 so that the demo stays short.

DEMO_DIR ?= out/demo
DEMO_FUNB ?= 1e-3
PYTHON ?= /usr/bin/python3
DEMO_ETAS := 0.2 0.3

$(DEMO_DIR)/sample.h5: | $(TOOL_BINS)
	@mkdir -p $(@D)
	$(BINDIR)/gen-sample --count 2000 --radius-ratio 3.5 --mean-radius 4.5e-3 --stress 20e3 \
	  --funb $(DEMO_FUNB) --seed 1 -o $@

# triaxial writes the saved states beside its output (grouped target).
$(DEMO_DIR)/triaxial.h5 $(foreach e,$(DEMO_ETAS),$(DEMO_DIR)/triaxial_eta$(e).h5) &: $(DEMO_DIR)/sample.h5 | $(TOOL_BINS)
	$(BINDIR)/triaxial $< --confining 100e3 --strain-rate 0.01 --axial-strain 0.03 \
	  --save-eta $(subst $(space),$(comma),$(DEMO_ETAS)) --funb $(DEMO_FUNB) -o $(DEMO_DIR)/triaxial.h5

$(DEMO_DIR)/stabilized.h5: $(DEMO_DIR)/triaxial_eta0.3.h5 | $(TOOL_BINS)
	$(BINDIR)/stabilize $< --funb $(DEMO_FUNB) -o $@

demo: deps
	@$(MAKE) --no-print-directory -j$$(nproc) all
	@$(MAKE) --no-print-directory $(DEMO_DIR)/stabilized.h5
	@$(PYTHON) pipelines/summarize.py $(DEMO_DIR)/sample.h5 $(DEMO_DIR)/triaxial.h5 $(DEMO_DIR)/stabilized.h5

comma := ,
space := $(empty) $(empty)
