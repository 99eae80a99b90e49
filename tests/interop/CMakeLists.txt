# The exported coordinator files run through other tools: fuzzylite 6 (library) and Octave's
# fuzzy-logic-toolkit (an octave process; Debian octave, octave-fuzzy-logic-toolkit, which
# scripts/deps.sh installs).
fhc_add_test(fhc_interop_tests
  SOURCES coordinator_oracle_test.cpp
  DEPS fhc::commands fhc::tune fhc::coord fhc::session PkgConfig::FUZZYLITE)
