fhc_add_test(fhc_replay_tests
  SOURCES replay_test.cpp
  DEPS fhc::replay fhc::commands fhc::cli)
