# find_package(fhc) alone, for tests/packaging/consumer-test.sh: -DFHC_COMPONENTS="a;b" asks
# for those components, none for the default (every installed component).
cmake_minimum_required(VERSION 3.21)
project(fhc_find_only LANGUAGES CXX)

if(DEFINED FHC_COMPONENTS)
  find_package(fhc REQUIRED COMPONENTS ${FHC_COMPONENTS})
else()
  find_package(fhc REQUIRED)
endif()
get_directory_property(imported IMPORTED_TARGETS)
list(JOIN imported " " imported)
message(STATUS "imported targets: ${imported}")
