# The paper's coordinators (§3–4): hysteresis switch, Table-1 crisp coordinator, Table-2
# fuzzy hysteresis coordinator, fhc's predictive coordinator, and the two-axis wrapper.
fhc_add_library(coord
  SOURCES src/coordinator.cpp src/params.cpp src/predictive_coordinator.cpp
  DEPS fhc::fuzzy fhc::core fhc::config_fields Eigen3::Eigen)
