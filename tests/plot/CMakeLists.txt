# The SVG test parses the output with a real XML parser (expat), not with string matching.
find_package(EXPAT REQUIRED)
fhc_add_test(fhc_plot_tests
  SOURCES ticks_test.cpp decimate_test.cpp render_test.cpp builders_test.cpp report_page_test.cpp
  DEPS fhc::plot EXPAT::EXPAT opencv_imgcodecs)
# Figure sets and the fhc-plot command, end to end through the binary.
fhc_add_test(fhc_plot_sets_tests SOURCES figure_sets_test.cpp
  DEPS fhc::plot fhc::session EXPAT::EXPAT opencv_imgcodecs)
target_compile_definitions(fhc_plot_sets_tests PRIVATE FHC_PLOT_BINARY="$<TARGET_FILE:fhc-plot>")
add_dependencies(fhc_plot_sets_tests fhc-plot)
# Publication figures: journal sizes, text boxes, the PDF through poppler's pdftoppm
# (poppler-utils), on sessions fhc-capture records.
fhc_add_test(fhc_plot_publication_tests SOURCES publication_test.cpp
  DEPS fhc::plot fhc::session opencv_imgcodecs opencv_imgproc)
add_dependencies(fhc_plot_publication_tests fhc-plot fhc-capture)
# Bounded memory: the incremental decimator against the old whole-array one, the
# sample columns, and the session/paper sets of streamed sessions against the same sessions
# read whole (SVG text byte for byte), on sessions fhc-capture records.
fhc_add_test(fhc_plot_streamed_tests SOURCES streamed_test.cpp
  DEPS fhc::plot fhc::session opencv_imgcodecs)
add_dependencies(fhc_plot_streamed_tests fhc-capture fhc-plot)
