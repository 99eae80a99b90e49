fhc_add_test(fhc_core_tests SOURCES math_test.cpp spsc_ring_test.cpp paths_test.cpp suggest_test.cpp
  number_format_test.cpp cpus_test.cpp atomic_file_test.cpp quantile_histogram_test.cpp
  DEPS fhc::core)
