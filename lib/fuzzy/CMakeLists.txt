# Fuzzy engine (DESIGN §6): membership functions, Mamdani inference with exact centre of
# area, validating build step, FLL / .fis export. Evaluation is header-only (templated on
# the scalar for ceres::Jet); parsing, formatting and export are compiled.
fhc_add_library(fuzzy
  SOURCES src/spec.cpp src/export.cpp
  DEPS fhc::core)
