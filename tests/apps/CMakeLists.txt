# End-to-end tests of the command-line tools, run as subprocesses.
# SERIAL: the SIGKILL test bounds the data a killed realtime capture loses (200 ms); beside a
# 2-thread Ceres test on a 2-core machine the capture itself is starved for longer than that.
fhc_add_test(fhc_capture_cli_tests SERIAL
  SOURCES capture_cli_test.cpp
  DEPS fhc::session)
add_dependencies(fhc_capture_cli_tests fhc-capture fhc-fit)

# The README's main job end to end on shortened exercises, with the tools just built
# every step must succeed and the script checks its own outputs.
add_test(NAME ReproducePaperQuick
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/reproduce-paper.sh --quick
          --bin $<TARGET_FILE_DIR:fhc-capture> ${CMAKE_CURRENT_BINARY_DIR}/reproduce-quick)
set_tests_properties(ReproducePaperQuick PROPERTIES TIMEOUT 1200 LABELS "e2e")

# fhc-replay and fhc-plot sweep at lab scale: status column, grouping, run ids, --jobs, --keep,
# atomic runs and --resume after SIGTERM.
fhc_add_test(fhc_replay_scale_cli_tests
  SOURCES replay_scale_cli_test.cpp
  DEPS fhc::session)
add_dependencies(fhc_replay_scale_cli_tests fhc-capture fhc-replay fhc-plot)
# Faults: I/O errors under a file-size limit, every stop signal, output locks. SERIAL: the
# realtime captures bound how soon a run stops (in ticks of a 1 kHz loop).
fhc_add_test(fhc_faults_cli_tests SERIAL
  SOURCES faults_cli_test.cpp
  DEPS fhc::session)
add_dependencies(fhc_faults_cli_tests fhc-capture fhc-replay fhc-plot fhc-tune)
# Cohort scale: --shard K/N and fhc-replay merge (rule, refusals, kill + resume + merge).
fhc_add_test(fhc_cohort_cli_tests
  SOURCES cohort_cli_test.cpp
  DEPS fhc::session)
add_dependencies(fhc_cohort_cli_tests fhc-capture fhc-replay)
# gzip-compressed samples: written by capture/replay --compress, read by every tool, refused
# when ambiguous, truncated or corrupt. gzip(1) is the independent oracle.
fhc_add_test(fhc_compressed_cli_tests
  SOURCES compressed_cli_test.cpp
  DEPS fhc::session)
add_dependencies(fhc_compressed_cli_tests fhc-capture fhc-replay fhc-plot)
# Cohort manifests: fhc-replay --manifest against the same sessions on the command line.
fhc_add_test(fhc_manifest_cli_tests
  SOURCES manifest_cli_test.cpp
  DEPS fhc::session)
add_dependencies(fhc_manifest_cli_tests fhc-capture fhc-replay fhc-fit)

# The reproduction's report page (OUT/report.html) in headless Chromium: every figure decodes,
# no console error, a screenshot (tests/apps/report-page/report.png). Installs Debian chromium
# when missing (scripts/deps.sh FHC_BROWSER_PACKAGES).
add_test(NAME ReportPageChromium
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report-page-test.sh ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE_DIR:fhc-capture> ${CMAKE_CURRENT_BINARY_DIR}/report-page)
# 900 s: the reproduction inside it takes ~30 s on the idle machine, several times that under
# ASan + UBSan beside the rest of the suite.
set_tests_properties(ReportPageChromium PROPERTIES TIMEOUT 900 LABELS "e2e;browser")
# Cohort figures and table: fhc-plot sweep --group session|subject|cohort (means with ±SD,
# refusals) and fhc-plot cohort, on sweeps fhc-replay makes of sessions of two subjects.
fhc_add_test(fhc_cohort_plot_cli_tests
  SOURCES cohort_plot_cli_test.cpp
  DEPS fhc::session fhc::plot)
add_dependencies(fhc_cohort_plot_cli_tests fhc-capture fhc-replay fhc-plot)
