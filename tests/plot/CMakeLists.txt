# The SVG test parses the output with a real XML parser (expat), not with string matching.
find_package(EXPAT REQUIRED)
fhc_add_test(fhc_plot_tests
  SOURCES ticks_test.cpp decimate_test.cpp render_test.cpp builders_test.cpp
  DEPS fhc::plot EXPAT::EXPAT opencv_imgcodecs)
