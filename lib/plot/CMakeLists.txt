# Figure renderer (DESIGN §9): figure model, layout, PNG (OpenCV + FreeType) and SVG backends,
# builders for fhc's figure kinds. Works on in-memory vectors or on series streamed back from
# sample columns (sample_columns.h: a session read once, long columns in temporary files).
# PDF through cairo (Debian libcairo2-dev), linked by its pkg-config library paths. PNG through
# libpng directly (libpng-dev): OpenCV's imgcodecs would load ~140 libraries (GDAL, GDCM,
# ...) at every start of fhc-plot.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED cairo)
fhc_add_library(plot
  SOURCES src/color.cpp src/ticks.cpp src/decimate.cpp src/text.cpp src/layout.cpp src/render.cpp
          src/builders.cpp src/figure_sets.cpp src/sweep_figures.cpp src/figure_files.cpp
          src/text_boxes.cpp src/render_pdf.cpp src/report_page.cpp src/markup.cpp
          src/sample_columns.cpp
  # Figure sets (figure_sets.h, figure_files.h) read sessions, and take the membership figures
  # from the fuzzy coordinator's own engines, so Figs. 5-6 show the sets it evaluates. What
  # a session's config says, the coordinator parameters and the fit figures' simulated
  # traces are inputs: lib/commands decodes configs (lib/experiment) and runs lib/ident.
  DEPS fhc::core fhc::config fhc::session fhc::coord opencv_core opencv_imgproc
  PRIVATE_DEPS Threads::Threads PNG::PNG ${CAIRO_LINK_LIBRARIES})
target_include_directories(fhc_plot PRIVATE ${CAIRO_INCLUDE_DIRS})
if(TARGET opencv_freetype)
  target_link_libraries(fhc_plot PRIVATE opencv_freetype)
  target_compile_definitions(fhc_plot PRIVATE FHC_PLOT_HAVE_FREETYPE=1)
else()
  message(STATUS "OpenCV freetype module not found: fhc plots fall back to Hershey text")
  target_compile_definitions(fhc_plot PRIVATE FHC_PLOT_HAVE_FREETYPE=0)
endif()
