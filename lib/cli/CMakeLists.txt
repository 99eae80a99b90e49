fhc_add_library(cli
  SOURCES src/options.cpp src/progress.cpp src/run.cpp
  DEPS fhc::core)
