fhc_add_test(fhc_rig_tests
  SOURCES closed_loop_test.cpp
  DEPS fhc::rig)
# Separate binary: it replaces the global operator new to count allocations.
fhc_add_test(fhc_rig_realtime_tests
  SOURCES loop_realtime_test.cpp
  DEPS fhc::rig)
