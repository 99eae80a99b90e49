# Fuzzy engine (DESIGN §6): membership functions, Mamdani inference with exact centre of
# area, validating build step, FLL / .fis export. Evaluation is header-only (templated on
# the scalar for ceres::Jet); parsing, formatting and export are compiled.
fhc_add_library(fuzzy
  SOURCES src/spec.cpp src/export.cpp
  DEPS fhc::core)

# fuzzylite 6 is the external oracle of the tests and the baseline of bench/fuzzy_bench; the
# library itself does not use it. GLOBAL so tests/ and bench/ share the imported target.
if(FHC_BUILD_TESTS OR FHC_BUILD_BENCH)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(FUZZYLITE REQUIRED IMPORTED_TARGET GLOBAL fuzzylite)
endif()
