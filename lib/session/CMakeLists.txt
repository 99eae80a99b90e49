fhc_add_library(session
  SOURCES src/number_format.cpp src/config.cpp
  DEPS fhc::core yaml-cpp Eigen3::Eigen)
