fhc_add_library(control
  SOURCES src/fuzzy_pd.cpp src/trajectory.cpp src/imc.cpp src/joint_controller.cpp src/robot_controller.cpp
  DEPS fhc::core fhc::model fhc::config_fields Eigen3::Eigen)
