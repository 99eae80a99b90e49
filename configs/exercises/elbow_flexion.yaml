# Built-in exercise 'elbow_flexion' (rig::BuiltinExercise; tests/rig/config_test.cpp checks that
# this file reads back exactly equal to it). Every key is optional except waypoint angles
# and load-event time/value; angles may be written in deg, times in s or ms.
name: elbow_flexion
description: "elbow flexion-extension between 45 and 100 deg, shoulder held at 55 deg"
duration: 20 s        # [s] total; the trajectory holds its last pose after its own end
arm_attached: true    # false: the arm is detached (identification runs)
# Minimum-jerk path in arm joint space [shoulder, elbow] (arm.h); the first waypoint is
# the start posture. move_time [s]: minimum-jerk move from the previous waypoint;
# dwell_time [s]: rest there afterwards. Four repetitions around the rest posture
# (55 deg, 70 deg) at the slow pace of passive rehabilitation.
waypoints:
  - {angles: [55 deg, 70 deg], move_time: 0 s, dwell_time: 0.5 s}
  - {angles: [55 deg, 100 deg], move_time: 2 s, dwell_time: 0.25 s}
  - {angles: [55 deg, 45 deg], move_time: 2 s, dwell_time: 0.25 s}
  - {angles: [55 deg, 100 deg], move_time: 2 s, dwell_time: 0.25 s}
  - {angles: [55 deg, 45 deg], move_time: 2 s, dwell_time: 0.25 s}
  - {angles: [55 deg, 100 deg], move_time: 2 s, dwell_time: 0.25 s}
  - {angles: [55 deg, 45 deg], move_time: 2 s, dwell_time: 0.25 s}
  - {angles: [55 deg, 100 deg], move_time: 2 s, dwell_time: 0.25 s}
  - {angles: [55 deg, 45 deg], move_time: 2 s, dwell_time: 0.25 s}
  - {angles: [55 deg, 70 deg], move_time: 1.5 s, dwell_time: 0 s}
# The paper's sudden load change (§5): at t = 10 s, mid-motion, the elbow suddenly resists
# with a constant 2 N·m (a preloaded torsion spring engaging in the elbow; about 13 N at
# robot 1's cuff). kind torque: value is the new added joint torque [N·m]; kind stiffness:
# the new torsion stiffness [N·m/rad].
load_events:
  - {time: 10 s, joint: elbow, kind: torque, value: 2}
