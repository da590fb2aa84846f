# SCALE=demo: the three chapters on a laptop in under an hour (2 cores):
# 1,000-2,000 spheres, 12 probe directions, F_unb 1e-4, shorter flows.
# Sizes follow the thesis scale (see thesis.mk for the time steps), except
# chapter 5's graded sample (the thesis PSD at r_mean 1 mm: a 5x larger time
# step than at 0.2 mm).
include pipelines/scales/ci.mk

CH3_COUNT := 1000
CH3_RADIUS_RATIO := 5
CH3_VOID_RATIOS := 0.8 0.75 0.7
CH3_SAMPLE_FUNB := 1e-4
CH3_AUTOCORR_WIDTH := 0.01
CH3_STRAINS := 0 0.025 0.05 0.075 0.1 0.125 0.15 0.175 0.2
CH3_STRAIN_RATE := 0.2
CH3_TRIAX_FUNB := 1e-4
CH3_TRANSPORT_RADII :=
CH3_FLOW_DURATION := 0.05

CH4_COUNT := 2000
CH4_SAMPLE_FUNB := 1e-4
CH4_STRAIN_RATE := 0.02
CH4_TRIAX_FUNB := 1e-4
CH4_ETAS := 0.2 0.35 0.45 0.55 0.6
# the states above the thesis's quasi-static limit (eta 0.45) that the
# 2,000-sphere sample reaches (Fig. 4.3 right)
CH4_DYNAMIC_ETAS := 0.55 0.6
CH4_STABILIZE_FUNB := 1e-4
CH4_THETAS := 0.5 30.5 60.5 90.5 120.5 150.5 180.5 210.5 240.5 270.5 300.5 330.5
CH4_PROBE_FUNB := 1e-4
CH4_SWEEP_MAGNITUDES := 1e3 2.5e3 10e3
CH4_ELASTIC_THETAS := $(CH4_THETAS)
CH4_MICRO_SAVE_EVERY := 1000
CH4_MICRO_BOX_HALF := 4
CH4_SLIDING_MAGNITUDES := 0.25e3 0.5e3 1e3 1.5e3 2.5e3 5e3 10e3
CH4_STIFFNESS_STEP := 0.005
CH4_STIFFNESS_MAGNITUDES := 0.5e3 1e3 2.5e3 5e3

# the loose sample collapses after 0.44 s of flow along z and bursts at 0.5 s
# along x (pipelines/README.md, "Chapter 5.1's collapse"): 0.1 s stopped before
CH5_LOOSE_DURATION := 1.0
CH5_LOOSE_SAVE_TIMES := 0.2 0.4 0.6 0.8
CH5_BURST_TAIL := 5e-3
CH5_LOOSE_BOX_HALF := 4
CH5_COUNT := 1000
# densified towards the thesis's e = 0.55 (walls keep a 1,000-sphere box looser)
CH5_VOID_RATIO := 0.6
CH5_SAMPLE_FUNB := 1e-2
CH5_STRAIN_RATE := 0.05
CH5_TRIAX_FUNB := 1e-4
CH5_ETAS := 0.3 0.5 0.7
CH5_STABILIZE_FUNB := 1e-4
CH5_FLOW_ETAS := 0.7
CH5_FLOW_GRADIENTS := 0.1 1
CH5_FLOW_DIRECTIONS := z x
CH5_FLOW_DURATION := 0.05
CH5_THETAS := $(CH4_THETAS)
CH5_PROBE_FUNB := 1e-4
# transport sweep (Fig. 5.25): 12 directions 30 deg apart, at r = r_min
CH5_SWEEP_DIRECTIONS := 12

# outlook: 10,000 particles of psd-outlook-ci.txt (about 1,700 coarse grains), a 0.02 s flow
OUTLOOK_COUNT := 10000
OUTLOOK_STABILIZE_FUNB := 1e-3
OUTLOOK_DURATION := 0.02
OUTLOOK_SAVE_TIMES := 0.005 0.01 0.015
OUTLOOK_THETAS := $(CH4_THETAS)
OUTLOOK_PROBE_FUNB := 1e-3

# stability maps: to 0.01; the graded sample up to the thesis's 0.9, the dense
# one (chapter 3's densest) at three stress ratios
STABMAP_TOLERANCE := 0.01
STABMAP_GRADED_ETAS := 0.8 0.9
STABMAP_DENSE_ETAS := 0.3 0.45 0.6
# convergence ladder: 1,000 (three draws), 2,000 (the demo's chapter 4
# sample: its rung n2000_s0 is that experiment), 5,000; chapter 4 at F_unb
# 1e-3, 1e-4 (the rung n1000_s0) and 1e-5 at N = 1,000
CONV_COUNTS := 1000 2000 5000
CONV_DRAWS := 0 1 2
CONV_DRAWN_COUNTS := 1000
CONV_FUNBS := 1e-3 1e-4 1e-5
CONV_FUNB_COUNT := 1000
CONV_CH4_ETAS := 0.35 0.45 0.55
CONV_CH4_THETAS := 30.5 210.5
CONV_LOOSE_DIRECTIONS := z x
