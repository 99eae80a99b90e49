# One thin main per tool, all alike: fhc::commands::Main dispatches (lib/commands).
foreach(tool capture replay fit tune plot)
  fhc_add_app(fhc-${tool} SOURCES fhc-${tool}.cpp DEPS fhc::commands)
endforeach()
