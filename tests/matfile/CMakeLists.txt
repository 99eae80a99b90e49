# fhc-plot export --format mat, end to end: sessions captured by fhc-capture, exported, read
# back by Octave's load (Debian octave; scripts/deps.sh installs it), compared with samples.csv.
fhc_add_test(fhc_matfile_tests
  SOURCES session_mat_cli_test.cpp
  DEPS fhc::matfile fhc::session yaml-cpp)
add_dependencies(fhc_matfile_tests fhc-capture fhc-plot)
