# lib/ident: Ceres identification of each robot's link and drive dynamics.
fhc_add_library(ident
  SOURCES src/parameters.cpp src/excitation.cpp src/data.cpp src/filter.cpp
          src/equation_error.cpp src/output_error.cpp src/validation.cpp src/fit.cpp
          src/plant_file.cpp src/sim_excitation.cpp src/run_fit.cpp src/load_torque.cpp
          src/gate.cpp
  DEPS fhc::model fhc::experiment fhc::session Ceres::ceres Eigen3::Eigen yaml-cpp)
