# lib/session: the session record (column table, writer thread, reader), session.yaml and
# the run metrics its summary (and fhc-replay's summary.csv) report.
fhc_add_library(session
  SOURCES src/record.cpp src/session.cpp src/writer.cpp src/metrics.cpp
          src/summary_csv.cpp src/compressed_samples.cpp
  DEPS fhc::core fhc::config yaml-cpp Eigen3::Eigen Threads::Threads ZLIB::ZLIB)
