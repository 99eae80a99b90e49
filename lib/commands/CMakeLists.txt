# lib/commands: the five commands (DESIGN §2, §10), COLMAP-style — option tables, parsing,
# help, printing; the domain libraries do the work. The only library that links fhc::cli.
fhc_add_library(commands
  SOURCES src/common.cpp src/main.cpp src/tools.cpp src/capture.cpp src/replay.cpp src/fit.cpp src/fit_arm.cpp
          src/tune.cpp src/plot.cpp src/plot_export.cpp src/plot_cohort.cpp src/plot_report.cpp
          src/plot_manifest.cpp
          src/docs.cpp
  DEPS fhc::core fhc::cli
  PRIVATE_DEPS fhc::rig fhc::replay fhc::ident fhc::tune fhc::plot fhc::matfile fhc::experiment fhc::config
               fhc::session)

# Man pages and bash completions, generated from the same option tables at build time and
# installed with the tools.
add_executable(fhc-docgen tools/docgen.cpp)
target_link_libraries(fhc-docgen PRIVATE fhc::commands fhc_build_flags)
set(FHC_TOOLS fhc-capture fhc-replay fhc-fit fhc-tune fhc-plot)
set(docs_dir ${CMAKE_CURRENT_BINARY_DIR}/docs)
set(doc_outputs)
foreach(tool IN LISTS FHC_TOOLS)
  list(APPEND doc_outputs ${docs_dir}/man1/${tool}.1 ${docs_dir}/completions/${tool})
endforeach()
add_custom_command(
  OUTPUT ${doc_outputs}
  COMMAND fhc-docgen ${docs_dir}
  DEPENDS fhc-docgen
  COMMENT "Generating man pages and bash completions from the option tables"
  VERBATIM)
add_custom_target(fhc_docs ALL DEPENDS ${doc_outputs})
foreach(tool IN LISTS FHC_TOOLS)
  install(FILES ${docs_dir}/man1/${tool}.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
  install(FILES ${docs_dir}/completions/${tool}
          DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
endforeach()
