fhc_add_library(core
  SOURCES src/status.cpp src/paths.cpp src/number_format.cpp src/suggest.cpp src/split.cpp src/quantity.cpp src/text.cpp src/cpus.cpp src/dir_lock.cpp src/atomic_file.cpp
  DEPS Threads::Threads)
target_compile_definitions(fhc_core PRIVATE
  FHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FHC_INSTALL_DATADIR_REL="${FHC_INSTALL_DATADIR}"
  FHC_INSTALL_DATADIR_ABS="${CMAKE_INSTALL_PREFIX}/${FHC_INSTALL_DATADIR}")
configure_file(include/fhc/core/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/fhc/core/version.h @ONLY)
target_include_directories(fhc_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/fhc/core/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fhc/core)
