fhc_add_library(cli
  SOURCES src/options.cpp src/progress.cpp
  DEPS fhc::core)
