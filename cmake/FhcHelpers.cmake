# Helper functions shared by lib/, apps/, tests/ and bench/.

# Warnings and sanitizers for every fhc target.
add_library(fhc_build_flags INTERFACE)
target_compile_options(fhc_build_flags INTERFACE -Wall -Wextra -Wpedantic)
if(FHC_WERROR)
  target_compile_options(fhc_build_flags INTERFACE -Werror)
endif()
if(FHC_SANITIZE)
  target_compile_options(fhc_build_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(fhc_build_flags INTERFACE -fsanitize=address,undefined)
endif()
install(TARGETS fhc_build_flags EXPORT fhcTargets)

# fhc_add_library(NAME [SOURCES ...] [DEPS ...] [PRIVATE_DEPS ...])
# Creates fhc_NAME (alias fhc::NAME) from lib/NAME: public headers in include/fhc/NAME/,
# sources in src/. Without SOURCES the library is header-only (INTERFACE).
function(fhc_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  set(target fhc_${name})
  if(ARG_SOURCES)
    add_library(${target} ${ARG_SOURCES})
    target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS} fhc_build_flags)
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME fhc_${name})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} INTERFACE ${ARG_DEPS})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  endif()
  add_library(fhc::${name} ALIAS ${target})
  install(TARGETS ${target} EXPORT fhcTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# fhc_add_test(NAME SOURCES ... [DEPS ...] [LABELS ...] [TIMEOUT s])
# One GoogleTest executable registered with ctest (test cases discovered individually).
function(fhc_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main fhc_build_flags)
  target_compile_definitions(${name} PRIVATE
    FHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FHC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

# fhc_add_app(NAME SOURCES ... DEPS ...): an installed command-line tool.
function(fhc_add_app name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} fhc_build_flags)
  install(TARGETS ${name} EXPORT fhcTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# fhc_add_bench(NAME SOURCES ... DEPS ...): a Google Benchmark program (not run by ctest).
function(fhc_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark fhc_build_flags)
endfunction()
