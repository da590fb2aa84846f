# SCALE=ci: the three chapters at a few hundred spheres, few directions, in
# minutes on 2 cores (`make all-chapters SCALE=ci`; `make test-chapters`).
# Copy this file (or demo.mk, thesis.mk) to run the studies on your own soil:
#   cp pipelines/scales/ci.mk my-soil.mk; edit; make chapter4 SCALE=my-soil SCALE_FILE=my-soil.mk
# Values are plain Make variables: numbers in SI units (m, Pa, 1/s, s, deg),
# lists separated by spaces. Write stress ratios and strains the way C's %g
# prints them (0.2, not 0.20): the tools name saved states that way.
#
# What ci changes against the thesis (thesis.mk): far fewer spheres, F_unb
# tolerances of 1e-3 instead of 1e-5, faster strain rates at the same inertial
# number range (I = rate d sqrt(rho/p) < 1e-3, still quasi-static), radius
# ratio 4 instead of 10 for chapters 3 and 4 (r_min sets the time step), void
# ratios that a 400-sphere box can reach (walls limit densification), short
# flow durations. Chapter 5's graded sample takes the thesis PSD (range 10,
# r_min = 0.48 r_mean: a larger time step than radius ratio 4 uniform by
# number) at r_mean = 1 mm.
#
# ci starts from the thesis parameters (thesis.mk, stated once there) and
# overrides only what it changes: counts, tolerances, rates, lists, durations.
include pipelines/scales/thesis.mk
# no checkpoints at this scale
DYN_FLAGS :=

# ---- Chapter 3: three samples, triaxial to 20 %, micro-analyses, flow ----
CH3_COUNT := 400
CH3_RADIUS_RATIO := 4
CH3_VOID_RATIOS := 0.8 0.77 0.74
# the triaxial test's isotropic stage re-equilibrates to CH3_TRIAX_FUNB
CH3_SAMPLE_FUNB := 1e-2
CH3_STRAIN_RATE := 2.0
CH3_TRIAX_FUNB := 1e-3
# states saved during the triaxial test (the curves of Fig. 3.6, 3.8, 3.11;
# thesis: every 1 %), the first the isotropic state; pore networks and
# transport at the four strains of the thesis's Fig. 3.14 and 3.17
CH3_STRAINS := 0 0.05 0.1 0.15 0.2
# Fig. 3.4: the chain definition's thresholds, each varied with the others at
# their defaults (1, 45 deg, 3), on the densest sample at eps_zz = 0
CH3_SENS_STRESS_RATIOS := 0.25 0.5 0.75 1 1.25 1.5 2
CH3_SENS_THETA_MAX := 15 30 45 60 75
CH3_SENS_MIN_LENGTH := 2 3 4 5 6
# autocorr: width of the 95 % confidence interval of each C(h) (eq. 3.9-3.10)
CH3_AUTOCORR_WIDTH := 0.02
# transport: particle radii in units of r_mean; empty = the tool's default
# (0 to 0.95 by 0.05)
CH3_TRANSPORT_RADII := 0 0.1 0.2 0.3 0.4 0.5
CH3_FLOW_DURATION := 0.005

# ---- Chapter 4: loose sample, states, directional analyses ----
# r_mean 3.37 mm, r_max = 3.5 r_min -> r_min = 1.50 mm: the thesis's sample
# size, from chapter 5.1's p0 = 151-152 Pa at I = 0.1 (an edge of 0.154 m
# at 10,000 spheres; pipelines/README.md, "Chapter 4's particle size"). The
# size enters the physics through the fluid-to-contact force ratio and the
# inertial number, whatever the count, so every scale uses it.
CH4_COUNT := 500
CH4_SAMPLE_FUNB := 1e-3
CH4_STRAIN_RATE := 0.05
CH4_TRIAX_FUNB := 1e-3
# The last two below the peak, in the dynamic regime: 500 spheres deform in
# bursts, and this sample's peak moves with any small change of the test
# (0.69 with the former servo gain 0.3, 0.55 with 0.9, the lateral stress
# within 0.1 % of sigma_0 in both; eta first reaches 0.5 at 3.3 %, 0.52 at
# 3.3 % and stays above them for 8 % and 4 % of the axial stage)
CH4_ETAS := 0.2 0.35 0.45 0.5 0.52
# Fig. 4.3 right: the states of CH4_ETAS in the triaxial test's dynamic regime
# (thesis: eta above 0.45, where eta rises in bursts); this 500-sphere sample
# bursts from eta about 0.45 on and peaks at 0.55 (2026-12-16)
CH4_DYNAMIC_ETAS := 0.5 0.52
CH4_STABILIZE_FUNB := 1e-3
CH4_THETAS := 0 45 90 135 180 225 270 315
CH4_PROBE_FUNB := 1e-3
CH4_SWEEP_MAGNITUDES := 1e3 10e3
CH4_ELASTIC_THETAS := $(CH4_THETAS)
CH4_MICRO_SAVE_EVERY := 2000
CH4_MICRO_BOX_HALF := 3
CH4_SLIDING_MAGNITUDES := 1e3 5e3 10e3
CH4_STIFFNESS_STEP := 0.01
CH4_STIFFNESS_MAGNITUDES := 1e3 5e3

# ---- Chapter 5: flow on the chapter 4 sample; widely graded sample ----
CH5_LOOSE_DURATION := 0.01
# states saved during the flow (s from its start) for the chains series
CH5_LOOSE_SAVE_TIMES := 0.0025 0.005 0.0075
CH5_BURST_TAIL := 2e-3
# control volumes of Fig. 5.15: half-width in r_mean around the initiation
# of each outburst (as CH4_MICRO_BOX_HALF)
CH5_LOOSE_BOX_HALF := 3
CH5_COUNT := 400
# 1 mm instead of the thesis 0.2 mm: 5x the time step, a ci-sized run
CH5_MEAN_RADIUS := 1e-3
# densified: as deposited with 35 deg friction (the thesis's e = 0.55 at
# 5,000 spheres) the 400-sphere box gives e = 0.72 and a peak eta of 0.43,
# below the states studied; 0.63 (about the densest the box reaches) peaks
# at eta = 1.01
CH5_VOID_RATIO := 0.63
CH5_SAMPLE_FUNB := 1e-2
CH5_STRAIN_RATE := 0.2
CH5_TRIAX_FUNB := 1e-3
# eta = 0 (isotropic) is the stabilized sample at CH5_CONFINING; then these
CH5_ETAS := 0.3 0.6
CH5_STABILIZE_FUNB := 1e-3
CH5_FLOW_ETAS := 0.6
CH5_FLOW_GRADIENTS := 1
CH5_FLOW_DIRECTIONS := z
CH5_FLOW_DURATION := 0.002
CH5_THETAS := 0 90 180 270
CH5_PROBE_FUNB := 1e-3
# directional analysis of transport (Fig. 5.25) on the stabilized states at
# CH5_FLOW_ETAS: transport --sweep N, theta = 360 k / N (8: 45 deg apart,
# with 0 = x and 90 = z, the flow directions, among them); particle radius
# r = r_min in r_mean (0.48, the thesis's, which the PSD table meets)
CH5_SWEEP_DIRECTIONS := 8

# ---- Outlook (sec. 6.2.1): a gap-graded sample under a horizontal flow ----
OUTLOOK_PSD := pipelines/scales/psd-outlook-ci.txt
OUTLOOK_COUNT := 1000
OUTLOOK_SAMPLE_FUNB := 2e-2
OUTLOOK_STABILIZE_FUNB := 1e-2
OUTLOOK_DURATION := 0.002
OUTLOOK_SAVE_TIMES := 0.001
OUTLOOK_THETAS := 0 90 180 270
OUTLOOK_PROBE_FUNB := 1e-2

# ---- Stability maps: a bracket of 0.05 (one or two rounds), the graded
# sample reaches the thesis's 0.9 (this sample peaks at 1.01); no dense map
# (it would add chapter 3's sample to chapter 4's report)
STABMAP_TOLERANCE := 0.05
STABMAP_GRADED_ETAS := 0.9
STABMAP_DENSE_ETAS :=
# ---- Convergence ladders (make convergence; in make test-chapters) ----
# two rungs of a few hundred spheres, two draws at the small one, chapter 4
# also at F_unb 1e-2 (ci's 1e-3 is the rung n300_s0 itself)
CONV_COUNTS := 300 600
CONV_DRAWS := 0 1
CONV_DRAWN_COUNTS := 300
CONV_FUNBS := 1e-2 1e-3
CONV_FUNB_COUNT := 300
CONV_CH4_ETAS := 0.35 0.45
CONV_CH4_THETAS := 210.5
CONV_LOOSE_DIRECTIONS := z
