fhc_add_test(tune_test SOURCES shape_test.cpp objective_test.cpp tuner_test.cpp
             DEPS fhc::tune fhc::coord fhc::rig fhc::ident Ceres::ceres)
# The bound: the optimal-control oracle on the 13 shared claim runs.
# About 7 s of CPU per claim run (2 threads), 13 runs; the timeout leaves room for a
# loaded one.
fhc_add_test(fhc_oracle_tests SOURCES oracle_test.cpp DEPS fhc::tune fhc::rig TIMEOUT 900)
# LM against the compass-search baseline on the same rollouts, both tuned shapes on held-out
# exercises and the claim runs' variants (≈ 1 min on 2 cores; bench/tune_methods.sh: the full).
fhc_add_test(fhc_tune_compare_tests SOURCES tune_compare_test.cpp ../rig/claim_runs.cpp
             DEPS fhc::tune fhc::rig TIMEOUT 300)
