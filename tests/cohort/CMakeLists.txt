# The cohort Snakemake workflow (scripts/cohort/Snakefile) end to end with the tools just
# built: locally with snakemake --cores 2, and on a single-node Slurm the test starts and
# stops itself (skipped, exit 77, when not root).
add_test(NAME Cohort.SnakemakeWorkflowLocal
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/workflow_test.sh $<TARGET_FILE_DIR:fhc-replay>
          ${CMAKE_CURRENT_BINARY_DIR}/workflow_local)
set_tests_properties(Cohort.SnakemakeWorkflowLocal PROPERTIES TIMEOUT 900 LABELS "e2e")
add_test(NAME Cohort.SnakemakeWorkflowSlurm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE_DIR:fhc-replay>
          ${CMAKE_CURRENT_BINARY_DIR}/workflow_slurm)
# RUN_SERIAL: slurmd takes the machine's CPUs as its node; 77 = not root (SKIP).
set_tests_properties(Cohort.SnakemakeWorkflowSlurm PROPERTIES TIMEOUT 900 LABELS "e2e"
  SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
