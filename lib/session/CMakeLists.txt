fhc_add_library(session
  SOURCES src/number_format.cpp src/config.cpp src/record.cpp src/session.cpp src/writer.cpp
  DEPS fhc::core yaml-cpp Eigen3::Eigen Threads::Threads)
