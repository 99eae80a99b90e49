# lib/rig: the per-tick control loop, the simulated DAQ backend, exercises, in-memory runs
# (and, with capture, the paced loop and the safety supervisor).
fhc_add_library(rig
  SOURCES src/sim_daq.cpp src/control_loop.cpp src/exercise.cpp src/sim_run.cpp
          src/config.cpp src/supervisor.cpp src/pacing.cpp src/capture.cpp
  DEPS fhc::core fhc::model fhc::control fhc::coord fhc::daq fhc::session)
