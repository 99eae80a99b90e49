fhc_add_test(fhc_ident_tests
  SOURCES ident_test.cpp pipeline_test.cpp
  DEPS fhc::ident fhc::session fhc::replay fhc::rig fhc::control fhc::plot fhc::commands
  TIMEOUT 600)
