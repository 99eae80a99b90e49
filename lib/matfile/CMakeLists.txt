# Sessions as MATLAB v7.3 (HDF5-based) .mat files through matio (Debian libmatio-dev, built
# with HDF5). matio is linked by its pkg-config library paths, not an imported target, so the
# installed package needs no find module for it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED matio)
fhc_add_library(matfile
  SOURCES src/mat_writer.cpp src/session_mat.cpp
  DEPS fhc::core fhc::session
  PRIVATE_DEPS ${MATIO_LINK_LIBRARIES} yaml-cpp)
target_include_directories(fhc_matfile PRIVATE ${MATIO_INCLUDE_DIRS})
