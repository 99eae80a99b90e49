# Parser fuzz harnesses (fuzz_NAME.cpp, one LLVMFuzzerTestOneInput each) and their seed
# corpora (corpus/NAME/; crashes found by fuzzing are added there as regression inputs).
#  - FHC_FUZZ=ON (clang; scripts/fuzz.sh): fuzz_NAME is a libFuzzer binary.
#  - otherwise: fuzz_NAME_corpus runs the harness once on every corpus input, registered
#    with ctest as FuzzCorpus.NAME, so the ordinary and the ASan + UBSan builds check them.
# NAME=DEPS (comma-separated libraries the harness links).
set(fhc_fuzz_harnesses
  config=fhc::experiment
  exercise=fhc::experiment,fhc::control
  session=fhc::experiment,fhc::session
  plant=fhc::ident
  summary=fhc::session
  coordinator=fhc::tune)

set(fhc_fuzz_targets)
foreach(entry IN LISTS fhc_fuzz_harnesses)
  string(REPLACE "=" ";" entry "${entry}")
  list(GET entry 0 name)
  list(GET entry 1 deps)
  string(REPLACE "," ";" deps "${deps}")
  if(FHC_FUZZ)
    set(target fuzz_${name})
    add_executable(${target} fuzz_${name}.cpp)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    set(target fuzz_${name}_corpus)
    add_executable(${target} fuzz_${name}.cpp fuzz_replay_main.cpp)
    add_test(NAME FuzzCorpus.${name}
             COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(FuzzCorpus.${name} PROPERTIES TIMEOUT 120
                         ENVIRONMENT "FHC_DATA_DIR=${PROJECT_SOURCE_DIR}")
  endif()
  target_link_libraries(${target} PRIVATE ${deps} fhc_build_flags)
  list(APPEND fhc_fuzz_targets ${target})
endforeach()
add_custom_target(fuzz_all DEPENDS ${fhc_fuzz_targets})
