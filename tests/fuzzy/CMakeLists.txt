find_package(PkgConfig REQUIRED)
pkg_check_modules(FUZZYLITE REQUIRED IMPORTED_TARGET fuzzylite)
fhc_add_test(fhc_fuzzy_tests
  SOURCES engine_test.cpp export_test.cpp allocation_counter.cpp
  DEPS fhc::fuzzy Ceres::ceres PkgConfig::FUZZYLITE)
