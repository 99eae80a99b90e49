# lib/experiment: what an experiment is made of, read from configs and sessions — the
# capture config and its schema, the exercise catalogue, the default controller setup, the
# resolution of config files + --set overrides, and the one reader of a session's resolved
# config (session_config.h) that replay, fit, tune and plot all use.
fhc_add_library(experiment
  SOURCES src/exercise.cpp src/control_setup.cpp src/capture_config.cpp src/resolve.cpp
          src/session_config.cpp src/trajectory_check.cpp src/manifest.cpp
  DEPS fhc::config fhc::core fhc::model fhc::control fhc::coord fhc::daq fhc::session
       Eigen3::Eigen yaml-cpp)
