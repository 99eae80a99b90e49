fhc_add_test(fhc_rig_tests
  SOURCES closed_loop_test.cpp fingerprint_test.cpp
  DEPS fhc::rig)
# The claim table of the coordinators (none / crisp / fuzzy / predictive on 13 cases).
fhc_add_test(fhc_claim_tests
  SOURCES claim_table_test.cpp claim_runs.cpp
  DEPS fhc::rig)
# Separate binary: it replaces the global operator new to count allocations.
fhc_add_test(fhc_rig_realtime_tests
  SOURCES loop_realtime_test.cpp
  DEPS fhc::rig fhc_test_alloc)
# Capture: configs, the supervisor, the paced loop with fault injection, teach-in.
fhc_add_test(fhc_capture_tests
  SOURCES config_test.cpp supervisor_test.cpp capture_test.cpp
  DEPS fhc::rig fhc_test_alloc)
