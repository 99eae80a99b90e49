# lib/ident: Ceres identification of each robot's link and drive dynamics.
fhc_add_library(ident
  SOURCES src/parameters.cpp src/excitation.cpp src/data.cpp src/filter.cpp
          src/equation_error.cpp src/output_error.cpp src/validation.cpp src/fit.cpp
          src/plant_file.cpp src/sim_excitation.cpp src/run_fit.cpp src/load_torque.cpp
          src/gate.cpp src/excitation_design.cpp src/arm_fit.cpp
  DEPS fhc::model fhc::experiment fhc::session fhc::config Ceres::ceres Eigen3::Eigen yaml-cpp)

# SuiteSparse (through Ceres' covariance) prints CHOLMOD errors with printf on stdout; fhc-fit
# routes them to stderr under -v and silences them otherwise (SetSolverLogging).
find_library(FHC_SUITESPARSECONFIG_LIBRARY suitesparseconfig)
find_path(FHC_SUITESPARSECONFIG_INCLUDE SuiteSparse_config.h PATH_SUFFIXES suitesparse)
if(FHC_SUITESPARSECONFIG_LIBRARY AND FHC_SUITESPARSECONFIG_INCLUDE)
  target_link_libraries(fhc_ident PRIVATE ${FHC_SUITESPARSECONFIG_LIBRARY})
  target_include_directories(fhc_ident SYSTEM PRIVATE ${FHC_SUITESPARSECONFIG_INCLUDE})
  target_compile_definitions(fhc_ident PRIVATE FHC_HAVE_SUITESPARSE_CONFIG=1)
endif()
