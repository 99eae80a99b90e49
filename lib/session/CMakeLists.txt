# lib/session: the session record (column table, writer thread, reader) and session.yaml.
fhc_add_library(session
  SOURCES src/record.cpp src/session.cpp src/writer.cpp
  DEPS fhc::core fhc::config yaml-cpp Eigen3::Eigen Threads::Threads)
