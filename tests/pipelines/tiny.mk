# A tiny scale for the incremental-recomputation tests (tests/pipelines/*.sh):
# chapter 4 only, 150 spheres, two states, four directions. Not a study.
# It starts from the ci values (a scale file may include another) and
# overrides chapter 4.
include pipelines/scales/ci.mk
CH4_COUNT := 150
CH4_RADIUS_RATIO := 3.5
CH4_MEAN_RADIUS := 4.5e-3
CH4_VOID_RATIO :=
CH4_SEED := 1
CH4_SAMPLE_STRESS := 20e3
CH4_SAMPLE_FUNB := 1e-2
CH4_CONFINING := 100e3
CH4_STRAIN_RATE := 0.2
CH4_AXIAL_STRAIN := 0.02
CH4_TRIAX_FUNB := 1e-2
CH4_ETAS := 0.2 0.3
CH4_DYNAMIC_ETAS :=
CH4_STABILIZE_FUNB := 1e-2
CH4_THETAS := 0 90 180 270
CH4_PROBE_MAGNITUDE := 5e3
CH4_PROBE_RATE := 142e3
CH4_PROBE_FUNB := 1e-2
CH4_SWEEP_ETA := 0.3
CH4_SWEEP_MAGNITUDES :=
CH4_ELASTIC_ETAS :=
CH4_ELASTIC_THETAS :=
CH4_MICRO_ETA :=
CH4_MICRO_THETA := 210.5
CH4_MICRO_SAVE_EVERY := 2000
CH4_RATTLER_ETAS :=
CH4_RTH_FACTOR := 0.5
CH4_TRANSIENT_THETAS :=
CH4_SLIDING_MAGNITUDES :=
CH4_STIFFNESS_SCALES :=
CH4_MICRO_MAGNITUDES :=
# no stability map (tests/pipelines/test_stability_map.sh asks for one)
STABMAP_SAMPLES :=
