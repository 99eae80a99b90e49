# Fake ADLINK D2K-DASK libraries the d2k backend loads by path: a complete one, and one
# without D2K_AO_VWriteChannel for the missing-symbol error.
add_library(fhc_fake_d2k SHARED fake_d2k.cpp)
target_link_libraries(fhc_fake_d2k PRIVATE fhc_build_flags)
add_library(fhc_fake_d2k_no_ao SHARED fake_d2k.cpp)
target_compile_definitions(fhc_fake_d2k_no_ao PRIVATE FAKE_D2K_WITHOUT_AO_WRITE)
target_link_libraries(fhc_fake_d2k_no_ao PRIVATE fhc_build_flags)

set(_fhc_daq_test_sources channel_map_test.cpp d2k_daq_test.cpp factory_test.cpp)
if(FHC_DAQ_HAVE_COMEDI)
  list(APPEND _fhc_daq_test_sources comedi_daq_test.cpp)
endif()
# The test links the fake directly (to drive it); dlopen of the same path returns that same
# loaded object, so the backend and the test see one fake card.
fhc_add_test(fhc_daq_tests SOURCES ${_fhc_daq_test_sources} DEPS fhc::daq fhc_fake_d2k fhc_test_alloc)
add_dependencies(fhc_daq_tests fhc_fake_d2k_no_ao)
target_compile_definitions(fhc_daq_tests PRIVATE
  FHC_FAKE_D2K_PATH="$<TARGET_FILE:fhc_fake_d2k>"
  FHC_FAKE_D2K_NO_AO_PATH="$<TARGET_FILE:fhc_fake_d2k_no_ao>")
