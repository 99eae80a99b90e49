# lib/tune: Ceres tuning of the fuzzy coordinator's membership functions.
fhc_add_library(tune
  SOURCES src/shape.cpp src/objective.cpp src/tuner.cpp src/run_tune.cpp src/coordinator_files.cpp
          src/coordinator_eval.cpp src/coordinator_import.cpp src/session_case.cpp src/oracle.cpp
  DEPS fhc::core fhc::coord fhc::fuzzy fhc::model fhc::experiment fhc::rig fhc::ident fhc::replay fhc::session Ceres::ceres
       Threads::Threads)
