fhc_add_test(fhc_coord_tests
  SOURCES coord_test.cpp fuzzy_coordinator_test.cpp predictive_coordinator_test.cpp
  DEPS fhc::coord Ceres::ceres PkgConfig::FUZZYLITE fhc_test_alloc)
