fhc_add_test(fhc_experiment_tests
  SOURCES session_config_test.cpp
  DEPS fhc::experiment)
