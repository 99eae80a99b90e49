fhc_add_test(fhc_control_tests
  SOURCES fuzzy_pd_test.cpp ts_network_test.cpp trajectory_test.cpp imc_test.cpp
  DEPS fhc::control)
