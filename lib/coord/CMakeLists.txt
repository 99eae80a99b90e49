# The paper's coordinators (§3–4): hysteresis switch, Table-1 crisp coordinator, Table-2
# fuzzy hysteresis coordinator, and the two-axis wrapper the control loop calls.
fhc_add_library(coord
  SOURCES src/coordinator.cpp src/params.cpp
  DEPS fhc::fuzzy fhc::core fhc::config_fields Eigen3::Eigen)
