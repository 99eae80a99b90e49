fhc_add_test(fhc_ident_tests
  SOURCES ident_test.cpp pipeline_test.cpp
  DEPS fhc::ident fhc::session fhc::replay fhc::rig fhc::control fhc::plot fhc::commands
  TIMEOUT 600)

# The fit quality gate on sessions the test captures (two 10 s output-error fits).
fhc_add_test(fhc_ident_gate_tests
  SOURCES gate_test.cpp
  DEPS fhc::ident fhc::session fhc::replay fhc::rig fhc::commands
  TIMEOUT 300)

# Output error's shooting segments by information: skipped still stretches, the cap, and a
# captured session that holds still before its excitation (one 20 s output-error fit).
fhc_add_test(fhc_ident_segment_tests
  SOURCES segments_test.cpp
  DEPS fhc::ident fhc::session fhc::rig fhc::commands yaml-cpp
  TIMEOUT 300)

# The designed excitation: limits, predicted against fitted σ, drawn truths (20 s fits).
fhc_add_test(fhc_ident_design_tests
  SOURCES excitation_design_test.cpp
  DEPS fhc::ident fhc::commands yaml-cpp
  TIMEOUT 600)

# The patient's arm identified from arm-attached exercise sessions (sim truth plants), the
# refusals and the rejection of a wrong plant, and fhc-fit arm's command line.
fhc_add_test(fhc_ident_arm_tests
  SOURCES arm_fit_test.cpp
  DEPS fhc::ident fhc::session fhc::rig fhc::commands yaml-cpp
  TIMEOUT 600)
