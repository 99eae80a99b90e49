# lib/commands: the five command lines in-process (tables, help, -v, typos, docs), and the
# installed man pages and bash completions.
fhc_add_test(fhc_commands_tests
  SOURCES conventions_test.cpp tune_test.cpp tune_bound_test.cpp coordinator_files_test.cpp
    tune_predictive_test.cpp
  DEPS fhc::commands fhc::cli fhc::tune fhc::coord fhc::rig fhc::ident Ceres::ceres)

# `cmake --install` into a scratch prefix, then man(1) and bash's completion on the result.
add_test(NAME Commands.InstalledManPagesAndCompletions
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_docs_test.sh ${PROJECT_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/install_docs)
set_tests_properties(Commands.InstalledManPagesAndCompletions PROPERTIES TIMEOUT 300)

# Each tool links only its own command's shared libraries (no OpenCV in fhc-replay). With
# BUILD_SHARED_LIBS the tools need libfhc_*.so instead, which need the rest.
if(NOT BUILD_SHARED_LIBS)
  add_test(NAME Commands.EachToolLoadsOnlyTheLibrariesItsCommandUses
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tool_libraries_test.sh ${PROJECT_BINARY_DIR})
endif()

# fhc-tune --session: sessions captured in the test, tuned, held out, refused; the identity with
# the shipped exercise; no per-tick allocation in a session's rollout (the counting new).
fhc_add_test(fhc_tune_sessions_tests
  SOURCES tune_sessions_test.cpp
  DEPS fhc::commands fhc::tune fhc::replay fhc::ident fhc_test_alloc)

# fhc-tune --session on sessions recorded with the predictive coordinator: tuned, held out, the
# coordinator.yaml identity, the refusal of mixed coordinator types.
fhc_add_test(fhc_tune_predictive_sessions_tests
  SOURCES tune_predictive_sessions_test.cpp
  DEPS fhc::commands fhc::tune fhc::replay)
