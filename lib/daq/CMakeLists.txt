# fhc::daq — DAQ device interface and the hardware backends (d2k via dlopen, comedi).
#
# FHC_WITH_COMEDI (top-level cache variable): ON = require comedilib, OFF = never build the
# comedi backend, AUTO = build it when pkg-config finds comedilib.
if(NOT FHC_WITH_COMEDI MATCHES "^(ON|OFF|AUTO)$")
  message(FATAL_ERROR "FHC_WITH_COMEDI must be ON, OFF or AUTO (got '${FHC_WITH_COMEDI}')")
endif()
set(_fhc_daq_comedi OFF)
if(NOT FHC_WITH_COMEDI STREQUAL "OFF")
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(FHC_COMEDI QUIET comedilib)
  endif()
  if(FHC_COMEDI_FOUND)
    set(_fhc_daq_comedi ON)
  elseif(FHC_WITH_COMEDI STREQUAL "ON")
    message(FATAL_ERROR "FHC_WITH_COMEDI=ON but pkg-config cannot find comedilib "
                        "(install libcomedi-dev, or use -DFHC_WITH_COMEDI=AUTO|OFF)")
  endif()
endif()
message(STATUS "fhc: comedi DAQ backend: ${_fhc_daq_comedi}")
# tests/daq reads this to decide whether to build the comedi tests.
set(FHC_DAQ_HAVE_COMEDI ${_fhc_daq_comedi} CACHE INTERNAL "comedi DAQ backend is built")

set(_fhc_daq_sources src/channel_map.cpp src/daq_device.cpp src/d2k_daq.cpp src/factory.cpp)
if(_fhc_daq_comedi)
  list(APPEND _fhc_daq_sources src/comedi_daq.cpp)
endif()
fhc_add_library(daq SOURCES ${_fhc_daq_sources} DEPS fhc::core fhc::config_fields ${CMAKE_DL_LIBS})
if(_fhc_daq_comedi)
  target_compile_definitions(fhc_daq PUBLIC FHC_DAQ_HAVE_COMEDI=1)
  if(FHC_COMEDI_INCLUDE_DIRS)
    target_include_directories(fhc_daq PUBLIC ${FHC_COMEDI_INCLUDE_DIRS})
  endif()
  if(FHC_COMEDI_LIBRARY_DIRS)
    target_link_directories(fhc_daq PUBLIC ${FHC_COMEDI_LIBRARY_DIRS})
  endif()
  # Plain library names (not the pkg-config imported target) keep the installed export simple.
  target_link_libraries(fhc_daq PUBLIC ${FHC_COMEDI_LIBRARIES})
endif()
