# lib/replay: ε sweeps over recorded sessions — signal replay through a coordinator and
# closed-loop replay through the capture loop on a plant (DESIGN §9).
fhc_add_library(replay
  SOURCES src/signal_replay.cpp src/closed_replay.cpp src/sweep.cpp
          src/fitted_plant.cpp src/shard.cpp
  DEPS fhc::core fhc::coord fhc::session fhc::experiment fhc::rig fhc::ident Threads::Threads)
