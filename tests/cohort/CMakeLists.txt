# The cohort Snakemake workflow (scripts/cohort/Snakefile) end to end with the tools just
# built, locally with snakemake --cores 2.
add_test(NAME Cohort.SnakemakeWorkflowLocal
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/workflow_test.sh $<TARGET_FILE_DIR:fhc-replay>
          ${CMAKE_CURRENT_BINARY_DIR}/workflow_local)
set_tests_properties(Cohort.SnakemakeWorkflowLocal PROPERTIES TIMEOUT 240 LABELS "e2e")
