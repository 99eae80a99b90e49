# One thin main per tool: the work lives in the tool's library, the main runs it through
# cli::RunTool (fhc-capture's main also parses its options and prints progress).
fhc_add_app(fhc-plot SOURCES fhc-plot.cpp DEPS fhc::plot fhc::cli)
fhc_add_app(fhc-replay SOURCES fhc-replay.cpp DEPS fhc::replay fhc::cli)
fhc_add_app(fhc-fit SOURCES fhc-fit.cpp DEPS fhc::ident fhc::cli)
fhc_add_app(fhc-capture SOURCES fhc-capture.cpp DEPS fhc::rig fhc::cli)
fhc_add_app(fhc-tune SOURCES fhc-tune.cpp DEPS fhc::tune fhc::cli)
