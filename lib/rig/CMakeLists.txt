# lib/rig: the runtime only — the per-tick control loop, the simulated DAQ backend, in-memory
# runs, pacing, the safety supervisor, fault injection, teach-in and capture (DESIGN §7).
fhc_add_library(rig
  SOURCES src/sim_daq.cpp src/control_loop.cpp src/sim_run.cpp
          src/supervisor.cpp src/pacing.cpp src/capture.cpp src/stop_signals.cpp
  DEPS fhc::core fhc::model fhc::control fhc::coord fhc::daq fhc::session fhc::experiment)
