# lib/model: the simulated rig (DESIGN §4). The differentiable parts (kinematics, dynamics,
# drives, arm) are header-only templates; the sources hold validation, IK and the plant.
fhc_add_library(model
  SOURCES src/scara.cpp src/scara_dynamics.cpp src/robot.cpp src/sensor.cpp src/arm.cpp
          src/rig.cpp src/rig_defaults.cpp
  DEPS fhc::core fhc::config_fields Eigen3::Eigen)
