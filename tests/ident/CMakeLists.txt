fhc_add_test(fhc_ident_tests
  SOURCES ident_test.cpp
  DEPS fhc::ident fhc::session
  TIMEOUT 600)
