# Packaging tests (label "packaging"): fhc as an installed package, and the library graph.

# An outside project consumes fhc::coord from a shared, per-component install (its own small
# build of this tree, only fhc_coord and what it links; ccache makes reruns cheap).
add_test(NAME packaging.consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer-test.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_GENERATOR} ${CMAKE_CXX_COMPILER}
          "${CMAKE_CXX_COMPILER_LAUNCHER}")
set_tests_properties(packaging.consumer PROPERTIES LABELS packaging TIMEOUT 300 PROCESSORS 2)

# Forbidden links between the libraries (the list is in check-deps.sh), on this build's
# graph (fhc-deps.txt, written at configure time).
add_test(NAME packaging.dependency_rules
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check-deps.sh ${PROJECT_BINARY_DIR})
set_tests_properties(packaging.dependency_rules PROPERTIES LABELS packaging TIMEOUT 60)
