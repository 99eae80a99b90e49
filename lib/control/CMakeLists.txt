fhc_add_library(control
  SOURCES src/fuzzy_pd.cpp src/trajectory.cpp src/imc.cpp src/joint_controller.cpp
  DEPS fhc::core Eigen3::Eigen)
