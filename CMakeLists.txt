cmake_minimum_required(VERSION 3.20)
project(fhc VERSION 0.1.0 DESCRIPTION "Fuzzy hysteresis coordinator toolchain" LANGUAGES CXX)

# fhc: toolchain for the two-robot upper-limb rehabilitation rig of
# "Fuzzy Hysteresis Coordinator for Neuro-Fuzzy Position Controlled Manipulators" (IFAC 2008).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FHC_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(FHC_WERROR "Treat warnings as errors" OFF)
option(FHC_BUILD_TESTS "Build the test suite" ON)
option(FHC_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ON)
# libFuzzer harnesses of the parsers (clang only; scripts/fuzz.sh): every fhc library is
# instrumented for coverage under ASan + UBSan and tests/fuzz builds one fuzzer per parser.
option(FHC_FUZZ "Build the libFuzzer parser harnesses (needs clang and libFuzzer)" OFF)
set(FHC_WITH_COMEDI "AUTO" CACHE STRING "Build the comedilib DAQ backend: ON, OFF or AUTO (on when found)")
option(BUILD_SHARED_LIBS "Build the fhc libraries as shared libraries (default: static)" OFF)

include(GNUInstallDirs)
if(BUILD_SHARED_LIBS)
  # Installed tools and libraries find the fhc libraries relative to themselves, so the
  # install prefix can move (bin/../lib, lib/../lib), and external libraries outside the
  # system directories where the build found them.
  set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)
endif()
include(cmake/FhcHelpers.cmake)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs freetype)

# Where installed tools look for their shipped configs and data (see lib/core/paths).
set(FHC_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/fhc")

add_subdirectory(lib)
add_subdirectory(apps)

if(FHC_FUZZ)
  add_subdirectory(tests/fuzz)
elseif(FHC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(FHC_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: benchmarks are not built")
  endif()
endif()

# --- install: tools, libraries with exported targets, shipped configs and data ---
# Install components: one per library (its name: headers, library, fhc_NAMETargets.cmake),
# "apps" (the tools), "data" (configs and trajectories), "cmake" (fhcConfig.cmake & co).
# A plain `cmake --install BUILD` installs them all.
install(DIRECTORY configs/ DESTINATION ${FHC_INSTALL_DATADIR}/configs COMPONENT data)
install(DIRECTORY data/ DESTINATION ${FHC_INSTALL_DATADIR}/data COMPONENT data)
# Last, when every fhc target is defined: the package files (and the apps' export), and
# BUILD/fhc-deps.txt for scripts/dep-graph.sh.
fhc_install_package()
