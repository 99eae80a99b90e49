# Helper functions shared by lib/, apps/, tests/ and bench/, and the per-component package
# (fhc_install_package, called once at the end of the top-level CMakeLists.txt).

# Where the CMake package files go: fhcConfig.cmake, fhcComponents.cmake, fhc_NAMETargets.cmake.
set(FHC_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/fhc)

# Warnings and sanitizers for every fhc target. Build-only: linked as
# $<BUILD_INTERFACE:fhc_build_flags> and never installed, so consumers of the installed
# (static) libraries inherit neither -Werror nor -fsanitize.
add_library(fhc_build_flags INTERFACE)
target_compile_options(fhc_build_flags INTERFACE -Wall -Wextra -Wpedantic)
if(FHC_WERROR)
  target_compile_options(fhc_build_flags INTERFACE -Werror)
endif()
if(FHC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FHC_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  target_compile_options(fhc_build_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                   -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(fhc_build_flags INTERFACE -fsanitize=address,undefined)
elseif(FHC_SANITIZE)
  target_compile_options(fhc_build_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(fhc_build_flags INTERFACE -fsanitize=address,undefined)
endif()

# fhc_add_library(NAME [SOURCES ...] [DEPS ...] [PRIVATE_DEPS ...])
# Creates fhc_NAME (alias fhc::NAME) from lib/NAME: public headers in include/fhc/NAME/,
# sources in src/. Without SOURCES the library is header-only (INTERFACE). Static or shared
# as BUILD_SHARED_LIBS says.
#
# Packaging: the library is the install component NAME, with its own export set
# (fhc_NAMETargets.cmake); every later install() in the calling lib/NAME/CMakeLists.txt that
# names no COMPONENT joins it too (e.g. core's generated version.h). What the component needs
# (fhc libraries, external packages) is read from the final link lists by fhc_install_package,
# so a new library needs no edit here.
function(fhc_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  set(target fhc_${name})
  if(ARG_SOURCES)
    add_library(${target} ${ARG_SOURCES})
    target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} PUBLIC ${ARG_DEPS}
                                    PRIVATE ${ARG_PRIVATE_DEPS} $<BUILD_INTERFACE:fhc_build_flags>)
    # The public headers are C++20: say so to consumers (the build already uses C++20).
    target_compile_features(${target} PUBLIC cxx_std_20)
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME fhc_${name}
      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} INTERFACE ${ARG_DEPS})
    target_compile_features(${target} INTERFACE cxx_std_20)
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  endif()
  add_library(fhc::${name} ALIAS ${target})
  set_property(GLOBAL APPEND PROPERTY FHC_LIBRARIES ${name})

  install(TARGETS ${target} EXPORT fhc_${name}Targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT ${name}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT ${name} NAMELINK_COMPONENT ${name}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ${name})
  install(EXPORT fhc_${name}Targets NAMESPACE fhc:: DESTINATION ${FHC_INSTALL_CMAKEDIR}
          COMPONENT ${name})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          COMPONENT ${name} PATTERN "*.in" EXCLUDE)
  set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME ${name} PARENT_SCOPE)
endfunction()

# fhc_add_test(NAME [SERIAL] SOURCES ... [DEPS ...] [LABELS ...] [TIMEOUT s])
# One GoogleTest executable registered with ctest (test cases discovered individually).
function(fhc_add_test name)
  cmake_parse_arguments(ARG "SERIAL" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main fhc_build_flags)
  # Test helpers shared by several binaries (tests/support/*.h).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE
    FHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FHC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  # SERIAL: the binary's tests measure wall-clock behaviour of a realtime process (how much
  # of a run survives SIGKILL), so ctest runs each of them with no other test beside it.
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} RUN_SERIAL ${serial} LABELS "${ARG_LABELS}")
endfunction()

# fhc_add_app(NAME SOURCES ... DEPS ...): an installed command-line tool (install component
# "apps"; exported as fhc::NAME by the package's "apps" component).
function(fhc_add_app name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} fhc_build_flags)
  # A tool records only the shared libraries its own code uses (fhc::commands is one static
  # library holding all five commands; without this every tool would load OpenCV's ~150
  # libraries at start-up, 0.2 s per process).
  target_link_options(${name} PRIVATE LINKER:--as-needed)
  install(TARGETS ${name} EXPORT fhc_appsTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
          COMPONENT apps)
  set_property(GLOBAL APPEND PROPERTY FHC_APPS ${name})
endfunction()

# fhc_add_bench(NAME SOURCES ... DEPS ...): a Google Benchmark program (not run by ctest).
function(fhc_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark fhc_build_flags)
endfunction()

# --- per-component package ----------------------------------------------------------------

# Extra find_dependency() arguments of an external package (as the top-level finds it).
set(_fhc_find_args_Eigen3 3.3 NO_MODULE)

# _fhc_external_package(ITEM OUT_PACKAGE OUT_COMPONENT): the package whose find_package()
# defines the imported target ITEM (and the component of it, for OpenCV's opencv_X), or ""
# when ITEM is a plain library or flag the linker resolves itself (${CMAKE_DL_LIBS}, comedi).
function(_fhc_external_package item out_package out_component)
  set(package "")
  set(component "")
  if(TARGET ${item})
    if(item MATCHES "^opencv_(.+)$")
      set(package OpenCV)
      set(component ${CMAKE_MATCH_1})
    elseif(item MATCHES "^yaml-cpp(::.+)?$")
      set(package yaml-cpp)
    elseif(item MATCHES "^(Ceres::.+|ceres)$")
      set(package Ceres)
    elseif(item MATCHES "^([A-Za-z0-9_.+-]+)::.+$" AND NOT item MATCHES "^PkgConfig::")
      # Threads::Threads, Eigen3::Eigen, and the usual Package::target convention.
      string(REGEX REPLACE "::.*$" "" package "${item}")
    else()
      message(WARNING "fhc: cannot tell which package provides the imported target '${item}'; "
                      "the installed fhc package will not find it for its consumers. Map it in "
                      "_fhc_external_package (cmake/FhcHelpers.cmake).")
    endif()
  endif()
  set(${out_package} "${package}" PARENT_SCOPE)
  set(${out_component} "${component}" PARENT_SCOPE)
endfunction()

# _fhc_link_items(TARGET PROPERTY OUT): the link items of a link-list property with the
# generator expressions an install sees resolved: $<BUILD_INTERFACE:x> dropped (build only),
# $<LINK_ONLY:x> and $<INSTALL_INTERFACE:x> unwrapped, directory markers (::@...) skipped.
function(_fhc_link_items target property out)
  get_target_property(raw ${target} ${property})
  set(items "")
  if(raw)
    foreach(item IN LISTS raw)
      while(item MATCHES "^\\$<(LINK_ONLY|INSTALL_INTERFACE):(.*)>$")
        set(item "${CMAKE_MATCH_2}")
      endwhile()
      if(item STREQUAL "" OR item MATCHES "^::@" OR item MATCHES "^\\$<BUILD_INTERFACE:")
        continue()
      endif()
      if(item MATCHES "\\$<")
        message(AUTHOR_WARNING "fhc: ${target}: link item '${item}' is not understood by "
                               "fhc_install_package; it is left out of the dependency files")
        continue()
      endif()
      list(APPEND items "${item}")
    endforeach()
  endif()
  list(REMOVE_DUPLICATES items)
  set(${out} "${items}" PARENT_SCOPE)
endfunction()

# _fhc_library_name(ITEM OUT): NAME when ITEM is an fhc library (fhc::NAME or fhc_NAME), else "".
function(_fhc_library_name item out)
  set(name "")
  if(TARGET ${item})
    get_target_property(real ${item} ALIASED_TARGET)
    if(NOT real)
      set(real ${item})
    endif()
    get_property(libraries GLOBAL PROPERTY FHC_LIBRARIES)
    if(real MATCHES "^fhc_(.+)$")
      if(CMAKE_MATCH_1 IN_LIST libraries)
        set(name ${CMAKE_MATCH_1})
      endif()
    endif()
  endif()
  set(${out} "${name}" PARENT_SCOPE)
endfunction()

# fhc_install_package(): after every library and app is defined. From the final link lists
# of the fhc_ targets it writes
#   BUILD/fhcComponents.cmake  installed next to fhcConfig.cmake: per component, the fhc
#                              components it needs (transitively, dependencies first) and
#                              the external packages (with components) its targets link;
#   BUILD/fhc-deps.txt         the library graph for scripts/dep-graph.sh:
#                              "direct NAME DEPS...", "all NAME DEPS...", "external NAME ITEMS...".
# and installs the package files (fhcConfig.cmake, fhcConfigVersion.cmake, fhcComponents.cmake)
# as install component "cmake", and the apps' export set (fhc_appsTargets.cmake) with "apps".
function(fhc_install_package)
  get_property(libraries GLOBAL PROPERTY FHC_LIBRARIES)
  get_property(apps GLOBAL PROPERTY FHC_APPS)

  # Direct fhc dependencies (PUBLIC and PRIVATE: a static library's private ones are linked by
  # its consumers, a shared one's are loaded with it) and the packages the export references.
  set(all_packages "")
  foreach(lib IN LISTS libraries)
    get_target_property(type fhc_${lib} TYPE)
    if(type STREQUAL "INTERFACE_LIBRARY")
      _fhc_link_items(fhc_${lib} INTERFACE_LINK_LIBRARIES linked)
    else()
      _fhc_link_items(fhc_${lib} LINK_LIBRARIES linked)
    endif()
    set(direct_${lib} "")
    set(external_${lib} "")
    foreach(item IN LISTS linked)
      _fhc_library_name(${item} dep)
      if(dep)
        list(APPEND direct_${lib} ${dep})
      else()
        list(APPEND external_${lib} ${item})
      endif()
    endforeach()
    list(REMOVE_DUPLICATES direct_${lib})
    # External packages: what the installed target references. That is its interface (with
    # a static library's private items as $<LINK_ONLY:>), and for a shared library also its
    # private shared libraries (IMPORTED_LINK_DEPENDENT_LIBRARIES, for the consumer's
    # -rpath-link); a shared library's private header-only or static items are not needed.
    _fhc_link_items(fhc_${lib} INTERFACE_LINK_LIBRARIES referenced)
    if(type STREQUAL "SHARED_LIBRARY")
      foreach(item IN LISTS linked)
        if(TARGET ${item} AND NOT item IN_LIST referenced)
          get_target_property(item_type ${item} TYPE)
          if(item_type MATCHES "^(SHARED|UNKNOWN)_LIBRARY$")
            list(APPEND referenced ${item})
          endif()
        endif()
      endforeach()
    endif()
    set(packages_${lib} "")
    foreach(item IN LISTS referenced)
      _fhc_library_name(${item} dep)
      if(dep)
        continue()
      endif()
      _fhc_external_package(${item} package component)
      if(package)
        list(APPEND packages_${lib} ${package})
        list(APPEND all_packages ${package})
        if(component)
          list(APPEND components_${lib}_${package} ${component})
        endif()
      endif()
    endforeach()
    list(REMOVE_DUPLICATES packages_${lib})
  endforeach()

  # Dependency order (each library after the ones it links); a cycle is an error.
  set(order "")
  set(pending ${libraries})
  while(pending)
    set(progress FALSE)
    foreach(lib IN LISTS pending)
      set(ready TRUE)
      foreach(dep IN LISTS direct_${lib})
        if(NOT dep IN_LIST order)
          set(ready FALSE)
        endif()
      endforeach()
      if(ready)
        list(APPEND order ${lib})
        list(REMOVE_ITEM pending ${lib})
        set(progress TRUE)
      endif()
    endforeach()
    if(NOT progress)
      message(FATAL_ERROR "fhc: the libraries ${pending} link each other in a cycle")
    endif()
  endwhile()

  # Transitive closures in dependency order, the closure's packages and their components.
  set(components_file "# Generated by fhc_install_package (cmake/FhcHelpers.cmake); read by fhcConfig.cmake.\n")
  string(APPEND components_file "# fhc_<c>_NEEDS: the components <c> loads (itself last, dependencies first);\n")
  string(APPEND components_file "# fhc_<c>_PACKAGES: the external packages its own targets link;\n")
  string(APPEND components_file "# fhc_<c>_<package>_COMPONENTS: the components of such a package it links.\n")
  set(deps_file "# fhc library graph, written at configure time by fhc_install_package (cmake/FhcHelpers.cmake).\n")
  string(APPEND deps_file "# direct NAME: the fhc libraries NAME links (PUBLIC and PRIVATE)\n")
  string(APPEND deps_file "# all NAME: every fhc library NAME links, directly or through others, in dependency order\n")
  string(APPEND deps_file "# external NAME: the other libraries and imported targets NAME links\n")
  set(component_names ${order})
  if(apps)
    list(APPEND component_names apps)
  endif()
  list(JOIN component_names " " names)
  string(APPEND components_file "set(fhc_COMPONENTS ${names})\n")
  list(REMOVE_DUPLICATES all_packages)
  foreach(package IN LISTS all_packages)
    if(DEFINED _fhc_find_args_${package})
      list(JOIN _fhc_find_args_${package} " " args)
      string(APPEND components_file "set(fhc_FIND_ARGS_${package} ${args})\n")
    endif()
  endforeach()
  foreach(lib IN LISTS order)
    set(closure "")
    foreach(dep IN LISTS direct_${lib})
      list(APPEND closure ${all_${dep}} ${dep})
    endforeach()
    set(all_${lib} "")
    foreach(candidate IN LISTS order)
      if(candidate IN_LIST closure)
        list(APPEND all_${lib} ${candidate})
      endif()
    endforeach()
    list(JOIN all_${lib} " " all)
    list(JOIN packages_${lib} " " packages)
    string(APPEND components_file "set(fhc_${lib}_NEEDS ${all} ${lib})\n")
    string(APPEND components_file "set(fhc_${lib}_PACKAGES ${packages})\n")
    foreach(package IN LISTS packages_${lib})
      if(components_${lib}_${package})
        list(REMOVE_DUPLICATES components_${lib}_${package})
        list(JOIN components_${lib}_${package} " " package_components)
        string(APPEND components_file "set(fhc_${lib}_${package}_COMPONENTS ${package_components})\n")
      endif()
    endforeach()
    list(JOIN direct_${lib} " " direct)
    list(JOIN external_${lib} " " external)
    string(APPEND deps_file "direct ${lib} ${direct}\nall ${lib} ${all}\nexternal ${lib} ${external}\n")
  endforeach()
  if(apps)
    # Imported executables: nothing to link, nothing to find.
    string(APPEND components_file "set(fhc_apps_NEEDS apps)\nset(fhc_apps_PACKAGES)\n")
  endif()
  file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/fhcComponents.cmake CONTENT "${components_file}" @ONLY)
  file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/fhc-deps.txt CONTENT "${deps_file}" @ONLY)

  include(CMakePackageConfigHelpers)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/fhcConfig.cmake.in
    ${PROJECT_BINARY_DIR}/fhcConfig.cmake
    INSTALL_DESTINATION ${FHC_INSTALL_CMAKEDIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/fhcConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  if(apps)
    install(EXPORT fhc_appsTargets NAMESPACE fhc:: DESTINATION ${FHC_INSTALL_CMAKEDIR} COMPONENT apps)
  endif()
  install(FILES ${PROJECT_BINARY_DIR}/fhcConfig.cmake
                ${PROJECT_BINARY_DIR}/fhcConfigVersion.cmake
                ${PROJECT_BINARY_DIR}/fhcComponents.cmake
          DESTINATION ${FHC_INSTALL_CMAKEDIR} COMPONENT cmake)
endfunction()
