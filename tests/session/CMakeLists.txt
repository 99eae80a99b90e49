fhc_add_test(fhc_session_tests
  SOURCES config_test.cpp
  DEPS fhc::session)
