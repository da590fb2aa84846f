# SCALE=thesis: the parameters of the thesis (Wautier 2018), chapter by
# chapter. Runs of hours to days: use a cluster (pipelines/README.md, "Clusters"):
#   make -j 300 chapter4 SCALE=thesis RUN='srun -n1 -c4' THREADS=4
# Every dynamic tool checkpoints and resumes, so rerunning the same make
# after an interruption continues where it stopped.
DYN_FLAGS := --checkpoint-every 200000 --resume
#
# Time steps from the thesis rates. Our step is dt = 0.6 r_min sqrt(rho/E) with
# rho = 3000 kg/m3, E = 356 MPa (Table 2.1), i.e. dt = 1.742e-3 s/m x r_min.
# - Chapter 4 states no particle size. Chapter 5.1's flows through its
#   sample at I = 0.1 have p0 = rho_f g I l = 151 Pa (z) and 152 Pa (x), an
#   edge of 0.154 m at 10,000 spheres: r_mean = 3.37 mm, r_min = 1.50 mm
#   (ci.mk; pipelines/README.md, "Chapter 4's particle size"). Its probe ramp
#   (5 kPa at 142 kPa/s in 10,000 steps, dt = 3.5e-6 s) is then
#   0.8 r_min sqrt(rho/E), YADE's common 0.8 PWaveTimeStep(); ours is
#   2.6e-6 s, and the same physical ramp takes 13,600 of our steps.
# - Chapter 3 states r_mean = 1 mm for its coupled runs; with r_max = 10 r_min,
#   r_min = 0.182 mm and dt = 3.17e-7 s. It is used for the whole chapter
#   (the dry results depend on the size only through dt).
# - Chapter 5.2 states r_mean = 0.2 mm and r_min = 0.48 r_mean = 0.096 mm
#   (the PSD table, pipelines/scales/psd-chapter5.txt, meets both), so our
#   step is dt = 1.67e-7 s. Its probe ramp, 5 kPa at 1,558 kPa/s "in 10,000
#   steps", implies a thesis step of 3.21e-7 s = 1.15 r_min sqrt(rho/E)
#   (YADE's step, not ours: about twice our 0.6 factor, and not chapter 4's
#   0.8: the thesis's step factor was not the same in every chapter). We keep the physical loading,
#   1,558 kPa/s, a 3.2 ms ramp that takes 19,200 of our steps: the probe's
#   response depends on the loading rate against the sample's inertia, not
#   on the step count. (The former table, not derived from the thesis,
#   had <r^3> = 3.55 r_mean^3; the rate was 3,090 kPa/s, for 10,000 steps.)
# - Probe magnitudes and rates of chapter 4 are the thesis values.

# Wall condition of every seep run: YADE FlowEngine's default, slip
# (pipelines/README.md, "Flow walls").
FLOW_WALLS := --slip-walls

# ---- Chapter 3 (3.1-3.4) ----
CH3_COUNT := 10000
CH3_RADIUS_RATIO := 10
CH3_MEAN_RADIUS := 1e-3
CH3_VOID_RATIOS := 0.8 0.7 0.6
CH3_SEED := 3
CH3_SAMPLE_STRESS := 20e3
CH3_SAMPLE_FUNB := 1e-5
CH3_CONFINING := 100e3
CH3_STRAIN_RATE := 0.01
CH3_AXIAL_STRAIN := 0.2
CH3_TRIAX_FUNB := 1e-5
CH3_STRAINS := 0 0.01 0.02 0.03 0.04 0.05 0.06 0.07 0.08 0.09 0.1 0.11 0.12 0.13 0.14 0.15 0.16 0.17 0.18 0.19 0.2
CH3_NETWORK_STRAINS := 0 0.05 0.1 0.2
CH3_PHASES := chained free all
# Fig. 3.4: the chain definition's thresholds, each varied with the others at
# their defaults (1, 45 deg, 3), on the densest sample at eps_zz = 0
CH3_SENS_STRESS_RATIOS := 0.25 0.5 0.75 0.9 1 1.1 1.25 1.5 2 3
CH3_SENS_THETA_MAX := 10 20 30 40 45 50 60 70 80
CH3_SENS_MIN_LENGTH := 2 3 4 5 6 7 8
CH3_AUTOCORR_WIDTH := 0.01
CH3_TRANSPORT_RADII :=
CH3_FLOW_GRADIENTS := 1 2 3
CH3_FLOW_DIRECTION := x
# Fig. 3.20: filtration is over after about 0.8 s
CH3_FLOW_DURATION := 1.0

# ---- Chapter 4 (4.1-4.6) ----
CH4_COUNT := 10000
CH4_RADIUS_RATIO := 3.5
CH4_MEAN_RADIUS := 3.37e-3
# as deposited at 20 kPa with 35 deg friction (thesis: e about 0.73)
CH4_VOID_RATIO :=
CH4_SEED := 1
CH4_SAMPLE_STRESS := 20e3
CH4_SAMPLE_FUNB := 1e-5
CH4_CONFINING := 100e3
CH4_STRAIN_RATE := 0.01
CH4_AXIAL_STRAIN := 0.06
CH4_TRIAX_FUNB := 1e-5
CH4_ETAS := 0.01 0.2 0.3 0.35 0.45 0.5 0.55 0.6 0.65
# Fig. 4.3 right: the dynamic regime of the triaxial test (eta above 0.45)
CH4_DYNAMIC_ETAS := 0.5 0.55 0.6 0.65
CH4_STABILIZE_FUNB := 1e-5
# 36 directions 10 deg apart, through 30.5 and 210.5 deg (Fig. 4.4-4.5)
CH4_THETAS := 0.5 10.5 20.5 30.5 40.5 50.5 60.5 70.5 80.5 90.5 100.5 110.5 120.5 130.5 140.5 150.5 160.5 170.5 \
  180.5 190.5 200.5 210.5 220.5 230.5 240.5 250.5 260.5 270.5 280.5 290.5 300.5 310.5 320.5 330.5 340.5 350.5
CH4_PROBE_MAGNITUDE := 5e3
CH4_PROBE_RATE := 142e3
CH4_PROBE_FUNB := 1e-5
CH4_SWEEP_ETA := 0.45
CH4_SWEEP_MAGNITUDES := 0.5e3 1e3 2.5e3 7e3 10e3
CH4_ELASTIC_ETAS := 0.45
CH4_ELASTIC_THETAS := $(CH4_THETAS)
# Fig. 4.26: eps_p, eps_p/20, eps_p/50, eps_p/100
CH4_EPS_P_FACTORS := 1 0.05 0.02 0.01
CH4_MICRO_ETA := 0.45
CH4_MICRO_THETA := 210.5
CH4_MICRO_SAVE_EVERY := 1000
# the micro-analysed probe at 1 and 5 kPa (Fig. 4.12-4.13, 4.19), control volume
# of half-width 4 r_mean (about a quarter of the sample's edge, as Fig. 4.12's)
CH4_MICRO_MAGNITUDES := 1e3 5e3
CH4_MICRO_BOX_HALF := 4
# Fig. 4.4-4.6 and 4.9: 30.5 and 210.5 deg, 14 magnitudes (the thesis does not
# list them: these span Fig. 4.7's range, denser around the 0.9 kPa threshold)
CH4_TRANSIENT_THETAS := 30.5 210.5
CH4_SLIDING_MAGNITUDES := 0.1e3 0.2e3 0.3e3 0.5e3 0.7e3 0.8e3 0.9e3 1e3 1.5e3 2e3 2.5e3 5e3 7e3 10e3
# Fig. 4.10-4.11: softened and stiffened samples (the thesis's stiffening fails
# at r = 1.025; its r values and stage size are not stated), F_unb < 1e-5
# after each stage, then the unstable direction at the same magnitudes
CH4_STIFFNESS_SCALES := 0.95 1.05
CH4_STIFFNESS_STEP := 0.005
CH4_STIFFNESS_THETA := 210.5
CH4_STIFFNESS_MAGNITUDES := $(CH4_SLIDING_MAGNITUDES)
CH4_RATTLER_ETAS := 0.35 0.45
CH4_RTH_FACTOR := 0.5

# ---- Chapter 5 (5.1-5.2) ----
CH5_LOOSE_ETA := 0.35
CH5_LOOSE_GRADIENT := 0.1
CH5_LOOSE_DIRECTIONS := z x
# Fig. 5.3: the collapse happens within about 1 s
CH5_LOOSE_DURATION := 1.5
CH5_LOOSE_SAVE_TIMES := 0.25 0.5 0.75 1 1.25
# the bursts last milliseconds: a state every ms inside them (at most 1,500
# states of the loose sample, about 1 MB each, if the whole run were a burst)
CH5_BURST_EVERY := 1e-3
CH5_BURST_TAIL := 0.01
CH5_BURST_ENERGY :=
# the control volumes of Fig. 5.15 around each outburst's initiation, as
# chapter 4's (Fig. 5.8 does not state their size)
CH5_LOOSE_BOX_HALF := 4
CH5_COUNT := 5000
CH5_PSD := pipelines/scales/psd-chapter5.txt
CH5_RADIUS_RATIO := 10
CH5_MEAN_RADIUS := 2e-4
# dense as deposited with 35 deg friction (thesis e = 0.55); F_unb 1.5e-2
CH5_VOID_RATIO :=
CH5_SEED := 5
CH5_SAMPLE_STRESS := 20e3
CH5_SAMPLE_FUNB := 1.5e-2
CH5_CONFINING := 100e3
CH5_STRAIN_RATE := 0.01
CH5_AXIAL_STRAIN := 0.03
CH5_TRIAX_FUNB := 1e-4
CH5_ETAS := 0.1 0.2 0.3 0.4 0.5 0.6 0.7 0.8 0.9
CH5_STABILIZE_FUNB := 1e-5
CH5_FLOW_ETAS := 0.7 0.9
CH5_FLOW_GRADIENTS := 0.1 1
CH5_FLOW_DIRECTIONS := z x
CH5_FLOW_DURATION := 1.0
CH5_THETAS := $(CH4_THETAS)
CH5_PROBE_MAGNITUDE := 5e3
CH5_PROBE_RATE := 1558e3
CH5_PROBE_FUNB := 1e-5
# transport sweep (Fig. 5.25): 36 directions 10 deg apart, theta in [0, 360),
# at r = r_min = 0.48 r_mean (the PSD table's r_min)
CH5_SWEEP_DIRECTIONS := 36
CH5_SWEEP_RADIUS := 0.48

# ---- Outlook (sec. 6.2.1): 50,000 gap-graded particles, I = 0.1 along x at
# 20 kPa. The thesis gives neither the gradation (pipelines/scales/psd-outlook.txt
# is an example with about 25 % fines) nor the flow's duration: 1 s, as the
# flows of chapter 5.
OUTLOOK_PSD := pipelines/scales/psd-outlook.txt
OUTLOOK_COUNT := 50000
OUTLOOK_SEED := 3
OUTLOOK_CONFINING := 20e3
OUTLOOK_VOID_RATIO :=
# F_unb is a mean over every particle (eq. 4.1), and 99 % of these are free
# fines with no force at all: at 1.5e-2 the radius expansion stopped with
# the coarse skeleton far from equilibrium (218 coarse-coarse contacts for
# 315 coarse grains), and it collapsed under stabilize's servo. At 1e-4 the
# expansion carries it to a stable skeleton (474 contacts, void ratio 0.436).
OUTLOOK_SAMPLE_FUNB := 1e-4
OUTLOOK_STABILIZE_FUNB := 1e-4
OUTLOOK_GRADIENT := 0.1
OUTLOOK_DURATION := 1.0
OUTLOOK_SAVE_TIMES := 0.25 0.5 0.75
OUTLOOK_THETAS := $(CH4_THETAS)
OUTLOOK_PROBE_MAGNITUDE := 1e3
OUTLOOK_PROBE_RATE := 300e3
OUTLOOK_PROBE_FUNB := 1e-4

# ---- Stability maps (pipelines/stabmap.mk): eta_c of the first cone bisected
# to STABMAP_TOLERANCE from the chapters' states (CH4_ETAS, CH5_ETAS, up to
# the graded sample's 0.9) and these extra states, new ones (a triaxial run
# from the sample to past the first crossing of eta, stabilize, cone search)
STABMAP_TOLERANCE := 0.01
STABMAP_MAX_ROUNDS := 8
STABMAP_LOOSE_ETAS :=
STABMAP_GRADED_ETAS :=
# chapter 3's densest sample along its triaxial path (none reused: chapter 3
# saves states by strain and stabilizes none)
STABMAP_DENSE_ETAS := 0.3 0.4 0.5 0.6 0.7
# ---- Convergence ladders (make convergence, pipelines/convergence.mk) ----
# Each rung is the chapters' own experiment with the count, the seed (draw
# k: the chapter's seed + k) and, on the tolerance ladder, chapter 4's F_unb
# changed: N up to the thesis's 10,000, three draws at the small rungs (a
# small sample is one draw of a random packing), and chapter 4 at F_unb
# 1e-3, 1e-4 (1e-5 is the rung n10000_s0 itself) at N = 10,000.
CONV_COUNTS := 1000 2000 5000 10000
CONV_DRAWS := 0 1 2
CONV_DRAWN_COUNTS := 1000 2000
CONV_FUNBS := 1e-3 1e-4 1e-5
CONV_FUNB_COUNT := 10000
CONV_EXPERIMENTS := ch4 loose ch3
CONV_FUNB_EXPERIMENTS := ch4
# the states around the thesis's first cone (0.45) and the loose sample's (0.35)
CONV_CH4_ETAS := 0.35 0.45 0.5 0.55
CONV_CH4_THETAS := 30.5 210.5
CONV_LOOSE_DIRECTIONS := z x
# chapter 3's numbers are those of the isotropic state (eps_zz = 0), saved
# before the axial stage: the rungs stop the test soon after it
CONV_CH3_AXIAL_STRAIN := 0.005
