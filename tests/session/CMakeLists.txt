fhc_add_test(fhc_session_tests
  SOURCES config_test.cpp record_test.cpp session_test.cpp crash_test.cpp
  DEPS fhc::session fhc_test_alloc)
