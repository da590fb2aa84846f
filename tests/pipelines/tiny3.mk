# A tiny scale for chapter 3's incremental-recomputation test
# (tests/pipelines/test_incremental_ch3.sh): two samples of 150 spheres,
# three states each, networks at two of them, one gradient. Not a study.
include pipelines/scales/ci.mk
CH3_COUNT := 150
CH3_VOID_RATIOS := 0.8 0.78
CH3_SAMPLE_FUNB := 2e-2
CH3_STRAIN_RATE := 4.0
CH3_AXIAL_STRAIN := 0.1
CH3_TRIAX_FUNB := 2e-2
CH3_STRAINS := 0 0.05 0.1
CH3_NETWORK_STRAINS := 0 0.1
CH3_SENS_STRESS_RATIOS := 1
CH3_SENS_THETA_MAX := 45
CH3_SENS_MIN_LENGTH := 3
CH3_AUTOCORR_WIDTH := 0.1
CH3_TRANSPORT_RADII := 0 0.2 0.4
CH3_FLOW_GRADIENTS := 1
CH3_FLOW_DURATION := 0.0005
