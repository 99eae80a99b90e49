fhc_add_test(fhc_fuzzy_tests
  SOURCES engine_test.cpp export_test.cpp
  DEPS fhc::fuzzy Ceres::ceres PkgConfig::FUZZYLITE fhc_test_alloc)
