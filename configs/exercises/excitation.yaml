# Identification excitation (issue 7, DESIGN §9) for fhc-fit: the arm is detached and each
# robot's cuff follows the forward kinematics of a per-joint multi-sine around the robot's
# posture at the arm's rest cuffs (joint 1 on odd, joint 2 on even harmonics of 0.1 Hz up to
# 2 Hz; within 0.2 rad of the stops and below 1.2 / 2.4 rad/s, under the safety supervisor's
# 3 rad/s). The CSV was written by `fhc-fit excitation --duration 20 --out
# data/trajectories/excitation.csv` for the shipped configs/rig/sim.yaml (the hand design; its
# header names the design, limits and predicted sigma); a rig with other geometry writes its own
# (--rig FILE), and `fhc-fit excitation --design optimal` writes the information-optimal one
# (README, "Designed excitation"; run it with --exercise FILE.csv). Record it with
#   fhc-capture --exercise excitation --coordinator none --out sessions/excite
# and fit with `fhc-fit sessions/excite --out plant.yaml`. No load events: the fit assumes
# the robots move free.
name: excitation
description: "identification multi-sine per joint, arm detached (fhc-fit)"
csv: trajectories/excitation.csv  # found under the data directory
duration: 20 s        # [s] the CSV's own length
arm_attached: false   # the robots move free: no arm, no tissue, no load events
