# Figure renderer (DESIGN §9): figure model, layout, PNG (OpenCV + FreeType) and SVG backends,
# builders for fhc's figure kinds. Works on in-memory vectors; fhc-plot reads the sessions.
fhc_add_library(plot
  SOURCES src/color.cpp src/ticks.cpp src/decimate.cpp src/text.cpp src/layout.cpp src/render.cpp
          src/builders.cpp
  DEPS fhc::core opencv_core opencv_imgproc opencv_imgcodecs)
if(TARGET opencv_freetype)
  target_link_libraries(fhc_plot PRIVATE opencv_freetype)
  target_compile_definitions(fhc_plot PRIVATE FHC_PLOT_HAVE_FREETYPE=1)
else()
  message(STATUS "OpenCV freetype module not found: fhc plots fall back to Hershey text")
  target_compile_definitions(fhc_plot PRIVATE FHC_PLOT_HAVE_FREETYPE=0)
endif()
