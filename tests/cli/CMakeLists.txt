fhc_add_test(fhc_cli_tests SOURCES options_test.cpp progress_test.cpp run_test.cpp DEPS fhc::cli)
