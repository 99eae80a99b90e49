fhc_add_test(fhc_config_tests
  SOURCES binder_test.cpp
  DEPS fhc::config)
