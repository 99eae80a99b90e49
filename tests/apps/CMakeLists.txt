# End-to-end tests of the command-line tools, run as subprocesses.
fhc_add_test(fhc_capture_cli_tests
  SOURCES capture_cli_test.cpp
  DEPS fhc::session)
add_dependencies(fhc_capture_cli_tests fhc-capture)
