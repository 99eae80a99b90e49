fhc_add_library(cli
  SOURCES src/options.cpp src/progress.cpp src/run.cpp src/short_flags.cpp
  DEPS fhc::core)
