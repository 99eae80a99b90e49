fhc_add_test(fhc_session_tests
  SOURCES record_test.cpp session_test.cpp crash_test.cpp metrics_test.cpp summary_csv_test.cpp
          sample_reader_test.cpp
  DEPS fhc::session fhc_test_alloc)
