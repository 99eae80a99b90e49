# The simulated rig (the default backend of every fhc tool): DAQ channel map, loop, safety
# limits, controller calibration and the simulated truth (DESIGN §4, §7; paper §5).
#
# Every value is SI; any value may carry a unit that converts ("3 mm", "55 deg", "1 kHz").
# Each line says [unit], the accepted range, and what it is. Every key is optional: an
# absent key keeps the C++ default (model::DefaultRigParams, rig::DefaultCaptureConfig),
# which this file states exactly (tests/rig/config_test.cpp checks it). Override any value
# from the command line: fhc-capture --set sim.robot1.joint1.drive.gear_ratio=224 ...
#
# Left to the code because they derive from the simulated rig (stating them here would
# silently go stale when the rig changes): each channel's adc_bits (the sensor's bits) and
# amplifier_gain (the drive's), and the controllers' calibration (counts -> rad, the
# nominal inverse of each simulated sensor). A real rig's file states them.
#
# Faults for testing the safety supervisor are injected under sim.faults (all absent here):
#   --set sim.faults.sensor_stuck.time=1.5 --set sim.faults.sensor_stuck.robot=2
# (the list is at the end of this file).
backend: sim  # (optional) DAQ backend: sim | d2k | comedi
daq:  # DAQ channel map and backend options
  channels:  # which AI/AO carries which joint, ranges and amplifier gains
    robot1_joint1:  # robot 1 joint 1
      ai_channel: 0  # range [0, 255] (optional) analog input of the potentiometer
      adc_min_v: -10  # [V] range [-100, 100] (optional) ADC range, lower end
      adc_max_v: 10  # [V] range [-100, 100] (optional) ADC range, upper end
      sensor_polarity: 1  # range [-1, 1] (optional) +1, or -1 when the voltage falls as the angle rises
      ao_channel: 0  # range [0, 255] (optional) analog output to the amplifier
      ao_min_v: -10  # [V] range [-100, 0] (optional) AO range, lower end
      ao_max_v: 10  # [V] range [0, 100] (optional) AO range, upper end
      motor_polarity: 1  # range [-1, 1] (optional) +1, or -1 for a motor wired in reverse
    robot1_joint2:  # robot 1 joint 2
      ai_channel: 1  # range [0, 255] (optional) analog input of the potentiometer
      adc_min_v: -10  # [V] range [-100, 100] (optional) ADC range, lower end
      adc_max_v: 10  # [V] range [-100, 100] (optional) ADC range, upper end
      sensor_polarity: 1  # range [-1, 1] (optional) +1, or -1 when the voltage falls as the angle rises
      ao_channel: 1  # range [0, 255] (optional) analog output to the amplifier
      ao_min_v: -10  # [V] range [-100, 0] (optional) AO range, lower end
      ao_max_v: 10  # [V] range [0, 100] (optional) AO range, upper end
      motor_polarity: 1  # range [-1, 1] (optional) +1, or -1 for a motor wired in reverse
    robot2_joint1:  # robot 2 joint 1
      ai_channel: 2  # range [0, 255] (optional) analog input of the potentiometer
      adc_min_v: -10  # [V] range [-100, 100] (optional) ADC range, lower end
      adc_max_v: 10  # [V] range [-100, 100] (optional) ADC range, upper end
      sensor_polarity: 1  # range [-1, 1] (optional) +1, or -1 when the voltage falls as the angle rises
      ao_channel: 2  # range [0, 255] (optional) analog output to the amplifier
      ao_min_v: -10  # [V] range [-100, 0] (optional) AO range, lower end
      ao_max_v: 10  # [V] range [0, 100] (optional) AO range, upper end
      motor_polarity: 1  # range [-1, 1] (optional) +1, or -1 for a motor wired in reverse
    robot2_joint2:  # robot 2 joint 2
      ai_channel: 3  # range [0, 255] (optional) analog input of the potentiometer
      adc_min_v: -10  # [V] range [-100, 100] (optional) ADC range, lower end
      adc_max_v: 10  # [V] range [-100, 100] (optional) ADC range, upper end
      sensor_polarity: 1  # range [-1, 1] (optional) +1, or -1 when the voltage falls as the angle rises
      ao_channel: 3  # range [0, 255] (optional) analog output to the amplifier
      ao_min_v: -10  # [V] range [-100, 0] (optional) AO range, lower end
      ao_max_v: 10  # [V] range [0, 100] (optional) AO range, upper end
      motor_polarity: 1  # range [-1, 1] (optional) +1, or -1 for a motor wired in reverse
  d2k:  # ADLINK D2K-DASK backend options
    library: libpci_dask2k.so  # (optional) dlopen() name or path of the D2K-DASK library
    card_type: 7  # (optional) D2K card type code (7 = DAQ_2501)
    card_number: 0  # (optional) card_num for D2K_Register_Card
    ai_reference: rse  # one of rse|diff|nrse (optional) AI ground reference
    ai_channels: 8  # range [1, 256] (optional) AI channels on the card
    ao_channels: 4  # range [1, 256] (optional) AO channels on the card
  comedi:  # comedilib backend options
    device: /dev/comedi0  # (optional) comedi device file
    ai_subdevice: -1  # range [-1, 255] (optional) -1: the card's first analog-input subdevice
    ao_subdevice: -1  # range [-1, 255] (optional) -1: the card's first analog-output subdevice
    ai_reference: ground  # one of ground|common|diff|other (optional) AI ground reference
loop:  # loop rate, pacing and scheduling
  rate_hz: 1000  # [Hz] range [10, 20000] (optional) control rate (the sim's zero-order-hold period is 1 / rate)
  pace: realtime  # one of realtime|free (optional) realtime: absolute deadlines; free: sim only, no waiting
  sched_fifo: true  # (optional) run the loop SCHED_FIFO when permitted
  fifo_priority: 49  # range [1, 99] (optional) SCHED_FIFO priority
  lock_memory: true  # (optional) mlockall when permitted
  cpu: -1  # range [-1, 1023] (optional) pin the loop to this CPU (-1: none)
safety:  # safety supervisor limits
  joint_margin: 0.1  # [rad] range [0, 1] (optional) software range of motion: this far inside the mechanical stops
  max_joint_speed: 3  # [rad/s] range [0.01, 100] (optional) joint speed limit
  speed_window: 10  # range [1, 100] (optional) ticks over which the joint speed is measured
  max_motor_volts: 24  # [V] range [0, 1000] (optional) motor voltage limit per joint
  rail_margin_counts: 2  # range [0, 1048576] (optional) a reading this close to 0 or full scale is a rail [counts]
  max_angle_step: 0.05  # [rad] range [1e-06, 7] (optional) largest plausible one-tick change of a joint angle
  frozen_time: 0.2  # [s] range [0.001, 100] (optional) identical counts this long on a driven joint: frozen sensor
  frozen_min_volts: 2  # [V] range [0, 1000] (optional) a joint counts as driven above this |u|
  twist_limit: 0.015  # [m] range [1e-04, 1] (optional) largest |e_A| allowed (arm twist)
  max_consecutive_overruns: 10  # range [1, 1e+06] (optional) consecutive overrun ticks that end the run
sim:  # the simulated rig (model/rig.h) and injected faults
  robot1:  # robot 1, holding the forearm
    geometry:  # link lengths, base pose, stops
      l1: 0.28  # [m] range [0.01, 2] (optional) joint 1 to joint 2
      l2: 0.28  # [m] range [0.01, 2] (optional) joint 2 to the cuff centre
      base:  # base pose in the table frame
        x: 0.12  # [m] range [-5, 5] (optional) base position in the table frame
        y: 0.62  # [m] range [-5, 5] (optional) base position in the table frame
        theta: 3.141592653589793  # [rad] range [-7, 7] (optional) rotation of the base x axis from the table x axis
      q_min: [-2.4, -2.6]  # [rad] range [-3.2, 3.2] (optional) mechanical stops, joints 1 and 2 (lower)
      q_max: [2.4, 2.6]  # [rad] range [-3.2, 3.2] (optional) mechanical stops, joints 1 and 2 (upper)
    elbow: positive  # one of positive|negative (optional) working configuration: sign of q2
    joint1:  # joint 1 (shoulder of the SCARA)
      link:  # the link this joint drives
        mass: 1.05  # [kg] range [0.001, 100] (optional) mass
        com: 0.22  # [m] range [0, 2] (optional) centre of mass from the proximal joint
        inertia: 0.008  # [kg·m²] range [0, 10] (optional) inertia about the centre of mass, normal to the table
      rotor_inertia: 1.15e-06  # [kg·m²] range [0, 1] (optional) motor rotor + gear input stage Jm (reflected: Jm·N²)
      drive:  # geared DC drive (drive.h)
        torque_constant: 0.0235  # [N·m/A] range [1e-04, 10] (optional) Kt (= back-EMF constant in V·s/rad)
        resistance: 2.18  # [Ω] range [0.001, 1000] (optional) terminal resistance R
        inductance: 0.00024  # [H] range [0, 1] (optional) armature inductance L (0: algebraic current)
        gear_ratio: 224  # [1] range [1, 10000] (optional) motor turns per joint turn N (paper §5: 224 link 1, 111 link 2)
        efficiency: 0.72  # [1] range [0.05, 1] (optional) gear head efficiency η when driving
        amplifier_gain: 2.4  # [1] range [0.001, 1000] (optional) motor volts per DAQ output volt
        voltage_limit: 24  # [V] range [0.1, 1000] (optional) amplifier saturation ±V_max
        current_smoothing: 1e-05  # [A] range [1e-09, 1] (optional) width of the smoothed |i| in the gear loss
        speed_smoothing: 0.05  # [rad/s] range [1e-06, 10] (optional) width of the smoothed sign(q̇) in the gear loss
      friction:  # joint friction at the output
        viscous: 0.05  # [N·m·s/rad] range [0, 100] (optional) viscous b
        coulomb: 0.12  # [N·m] range [0, 100] (optional) Coulomb level τc
        stribeck_peak: 0.12  # [N·m] range [0, 100] (optional) break-away torque τs (= τc: no Stribeck effect)
        stribeck_speed: 0.05  # [rad/s] range [1e-06, 10] (optional) Stribeck speed vs
        smoothing_speed: 0.001  # [rad/s] range [1e-09, 1] (optional) width of the smoothed sign
      sensor:  # potentiometer + ADC (sensor.h)
        bits: 14  # range [1, 24] (optional) ADC resolution (DAQ-2501: 14)
        angle_low: -2.8  # [rad] range [-7, 7] (optional) joint angle read as 0 counts
        angle_high: 2.8  # [rad] range [-7, 7] (optional) joint angle read as full scale
        noise_counts: 0.5  # [1] range [0, 1000] (optional) σ of the Gaussian wiper/ADC noise [counts]
    joint2:  # joint 2 (elbow of the SCARA)
      link:  # the link this joint drives
        mass: 0.6  # [kg] range [0.001, 100] (optional) mass
        com: 0.198  # [m] range [0, 2] (optional) centre of mass from the proximal joint
        inertia: 0.0051  # [kg·m²] range [0, 10] (optional) inertia about the centre of mass, normal to the table
      rotor_inertia: 1.15e-06  # [kg·m²] range [0, 1] (optional) motor rotor + gear input stage Jm (reflected: Jm·N²)
      drive:  # geared DC drive (drive.h)
        torque_constant: 0.0235  # [N·m/A] range [1e-04, 10] (optional) Kt (= back-EMF constant in V·s/rad)
        resistance: 2.18  # [Ω] range [0.001, 1000] (optional) terminal resistance R
        inductance: 0.00024  # [H] range [0, 1] (optional) armature inductance L (0: algebraic current)
        gear_ratio: 111  # [1] range [1, 10000] (optional) motor turns per joint turn N (paper §5: 224 link 1, 111 link 2)
        efficiency: 0.75  # [1] range [0.05, 1] (optional) gear head efficiency η when driving
        amplifier_gain: 2.4  # [1] range [0.001, 1000] (optional) motor volts per DAQ output volt
        voltage_limit: 24  # [V] range [0.1, 1000] (optional) amplifier saturation ±V_max
        current_smoothing: 1e-05  # [A] range [1e-09, 1] (optional) width of the smoothed |i| in the gear loss
        speed_smoothing: 0.05  # [rad/s] range [1e-06, 10] (optional) width of the smoothed sign(q̇) in the gear loss
      friction:  # joint friction at the output
        viscous: 0.015  # [N·m·s/rad] range [0, 100] (optional) viscous b
        coulomb: 0.06  # [N·m] range [0, 100] (optional) Coulomb level τc
        stribeck_peak: 0.06  # [N·m] range [0, 100] (optional) break-away torque τs (= τc: no Stribeck effect)
        stribeck_speed: 0.05  # [rad/s] range [1e-06, 10] (optional) Stribeck speed vs
        smoothing_speed: 0.001  # [rad/s] range [1e-09, 1] (optional) width of the smoothed sign
      sensor:  # potentiometer + ADC (sensor.h)
        bits: 14  # range [1, 24] (optional) ADC resolution (DAQ-2501: 14)
        angle_low: -2.8  # [rad] range [-7, 7] (optional) joint angle read as 0 counts
        angle_high: 2.8  # [rad] range [-7, 7] (optional) joint angle read as full scale
        noise_counts: 0.5  # [1] range [0, 1000] (optional) σ of the Gaussian wiper/ADC noise [counts]
  robot2:  # robot 2, holding the upper arm
    geometry:  # link lengths, base pose, stops
      l1: 0.28  # [m] range [0.01, 2] (optional) joint 1 to joint 2
      l2: 0.28  # [m] range [0.01, 2] (optional) joint 2 to the cuff centre
      base:  # base pose in the table frame
        x: 0.4  # [m] range [-5, 5] (optional) base position in the table frame
        y: 0.4  # [m] range [-5, 5] (optional) base position in the table frame
        theta: -2.8797932657906435  # [rad] range [-7, 7] (optional) rotation of the base x axis from the table x axis
      q_min: [-2.4, -2.6]  # [rad] range [-3.2, 3.2] (optional) mechanical stops, joints 1 and 2 (lower)
      q_max: [2.4, 2.6]  # [rad] range [-3.2, 3.2] (optional) mechanical stops, joints 1 and 2 (upper)
    elbow: positive  # one of positive|negative (optional) working configuration: sign of q2
    joint1:  # joint 1 (shoulder of the SCARA)
      link:  # the link this joint drives
        mass: 1.05  # [kg] range [0.001, 100] (optional) mass
        com: 0.22  # [m] range [0, 2] (optional) centre of mass from the proximal joint
        inertia: 0.008  # [kg·m²] range [0, 10] (optional) inertia about the centre of mass, normal to the table
      rotor_inertia: 1.15e-06  # [kg·m²] range [0, 1] (optional) motor rotor + gear input stage Jm (reflected: Jm·N²)
      drive:  # geared DC drive (drive.h)
        torque_constant: 0.0235  # [N·m/A] range [1e-04, 10] (optional) Kt (= back-EMF constant in V·s/rad)
        resistance: 2.18  # [Ω] range [0.001, 1000] (optional) terminal resistance R
        inductance: 0.00024  # [H] range [0, 1] (optional) armature inductance L (0: algebraic current)
        gear_ratio: 224  # [1] range [1, 10000] (optional) motor turns per joint turn N (paper §5: 224 link 1, 111 link 2)
        efficiency: 0.72  # [1] range [0.05, 1] (optional) gear head efficiency η when driving
        amplifier_gain: 2.4  # [1] range [0.001, 1000] (optional) motor volts per DAQ output volt
        voltage_limit: 24  # [V] range [0.1, 1000] (optional) amplifier saturation ±V_max
        current_smoothing: 1e-05  # [A] range [1e-09, 1] (optional) width of the smoothed |i| in the gear loss
        speed_smoothing: 0.05  # [rad/s] range [1e-06, 10] (optional) width of the smoothed sign(q̇) in the gear loss
      friction:  # joint friction at the output
        viscous: 0.05  # [N·m·s/rad] range [0, 100] (optional) viscous b
        coulomb: 0.12  # [N·m] range [0, 100] (optional) Coulomb level τc
        stribeck_peak: 0.12  # [N·m] range [0, 100] (optional) break-away torque τs (= τc: no Stribeck effect)
        stribeck_speed: 0.05  # [rad/s] range [1e-06, 10] (optional) Stribeck speed vs
        smoothing_speed: 0.001  # [rad/s] range [1e-09, 1] (optional) width of the smoothed sign
      sensor:  # potentiometer + ADC (sensor.h)
        bits: 14  # range [1, 24] (optional) ADC resolution (DAQ-2501: 14)
        angle_low: -2.8  # [rad] range [-7, 7] (optional) joint angle read as 0 counts
        angle_high: 2.8  # [rad] range [-7, 7] (optional) joint angle read as full scale
        noise_counts: 0.5  # [1] range [0, 1000] (optional) σ of the Gaussian wiper/ADC noise [counts]
    joint2:  # joint 2 (elbow of the SCARA)
      link:  # the link this joint drives
        mass: 0.6  # [kg] range [0.001, 100] (optional) mass
        com: 0.198  # [m] range [0, 2] (optional) centre of mass from the proximal joint
        inertia: 0.0051  # [kg·m²] range [0, 10] (optional) inertia about the centre of mass, normal to the table
      rotor_inertia: 1.15e-06  # [kg·m²] range [0, 1] (optional) motor rotor + gear input stage Jm (reflected: Jm·N²)
      drive:  # geared DC drive (drive.h)
        torque_constant: 0.0235  # [N·m/A] range [1e-04, 10] (optional) Kt (= back-EMF constant in V·s/rad)
        resistance: 2.18  # [Ω] range [0.001, 1000] (optional) terminal resistance R
        inductance: 0.00024  # [H] range [0, 1] (optional) armature inductance L (0: algebraic current)
        gear_ratio: 111  # [1] range [1, 10000] (optional) motor turns per joint turn N (paper §5: 224 link 1, 111 link 2)
        efficiency: 0.75  # [1] range [0.05, 1] (optional) gear head efficiency η when driving
        amplifier_gain: 2.4  # [1] range [0.001, 1000] (optional) motor volts per DAQ output volt
        voltage_limit: 24  # [V] range [0.1, 1000] (optional) amplifier saturation ±V_max
        current_smoothing: 1e-05  # [A] range [1e-09, 1] (optional) width of the smoothed |i| in the gear loss
        speed_smoothing: 0.05  # [rad/s] range [1e-06, 10] (optional) width of the smoothed sign(q̇) in the gear loss
      friction:  # joint friction at the output
        viscous: 0.015  # [N·m·s/rad] range [0, 100] (optional) viscous b
        coulomb: 0.06  # [N·m] range [0, 100] (optional) Coulomb level τc
        stribeck_peak: 0.06  # [N·m] range [0, 100] (optional) break-away torque τs (= τc: no Stribeck effect)
        stribeck_speed: 0.05  # [rad/s] range [1e-06, 10] (optional) Stribeck speed vs
        smoothing_speed: 0.001  # [rad/s] range [1e-09, 1] (optional) width of the smoothed sign
      sensor:  # potentiometer + ADC (sensor.h)
        bits: 14  # range [1, 24] (optional) ADC resolution (DAQ-2501: 14)
        angle_low: -2.8  # [rad] range [-7, 7] (optional) joint angle read as 0 counts
        angle_high: 2.8  # [rad] range [-7, 7] (optional) joint angle read as full scale
        noise_counts: 0.5  # [1] range [0, 1000] (optional) σ of the Gaussian wiper/ADC noise [counts]
  arm:  # the patient's arm model (arm.h)
    shoulder: [0, 0]  # [m] range [-5, 5] (optional) fixed shoulder joint in the table frame
    upper_arm_length: 0.26  # [m] range [0.05, 1] (optional) shoulder to elbow l_u
    forearm_length: 0.204  # [m] range [0.05, 1] (optional) elbow to wrist l_f
    upper_arm:  # upper arm mass properties (com from shoulder)
      mass: 0.78  # [kg] range [0.001, 100] (optional) mass
      com: 0.113  # [m] range [0, 2] (optional) centre of mass from the proximal joint
      inertia: 0.0055  # [kg·m²] range [0, 10] (optional) inertia about the centre of mass, normal to the table
    forearm:  # forearm + hand mass properties (com from elbow)
      mass: 0.62  # [kg] range [0.001, 100] (optional) mass
      com: 0.139  # [m] range [0, 2] (optional) centre of mass from the proximal joint
      inertia: 0.0056  # [kg·m²] range [0, 10] (optional) inertia about the centre of mass, normal to the table
    upper_arm_cuff: 0.143  # [m] range [0, 1] (optional) robot 2's cuff, distance from the shoulder a2
    forearm_cuff: 0.153  # [m] range [0, 1] (optional) robot 1's cuff, distance from the elbow a1
    tissue_stiffness: [2000, 2000]  # [N/m] range [0, 1e+06] (optional) cuff tissue springs k [forearm cuff, upper-arm cuff]
    tissue_damping: [15, 15]  # [N·s/m] range [0, 10000] (optional) cuff tissue dampers d [forearm cuff, upper-arm cuff]
    joint_stiffness: [0.6, 0.4]  # [N·m/rad] range [0, 1000] (optional) torsion springs κ [shoulder, elbow] (paper §5)
    joint_rest: [0.9599310885968813, 1.2217304763960306]  # [rad] range [-7, 7] (optional) spring rest angles = rest posture [shoulder, elbow]
    joint_damping: [0.05, 0.05]  # [N·m·s/rad] range [0, 100] (optional) joint viscosity β [shoulder, elbow]
  substeps: 4  # range [1, 1000] (optional) integration steps per control period (ETDRK4: RK4 with the currents exact)
  seed: 1  # (optional) sensor noise seed
  arm_attached: true  # (optional) false: robots move free (identification); the exercise may also detach it
  load_events:  # load changes on top of the exercise's own (sorted by time)
    []
  # Faults to inject (sim backend only), each an optional section; none by default:
  #   sensor_stuck:  {time, robot, joint}            a potentiometer reading freezes
  #   sensor_rail:   {time, robot, joint, high}      a reading goes to an ADC rail
  #   sensor_jump:   {time, robot, joint, counts}    a reading jumps by an offset
  #   joint_push:    {time, robot, joint, speed, duration}  a joint is forced along [rad/s]
  #   twist:         {time}                          robot 1's amplifiers fail: robot 2
  #                                                  carries on and twists the arm
  #   overrun_burst: {time, ticks, stall}            the loop stalls [s] for some ticks
  #   command_offset: {time, robot, offset}          a robot's IMC command is displaced [m]
  faults: {}
