# Controllers and coordinator (DESIGN §5–6; paper §3–4): per robot the neuro-fuzzy Cartesian
# internal model controller around two neuro-fuzzy joint controllers, and the coordinator.
#
# Every value is SI ("3 mm", "30 deg" also work); each line says [unit], range and meaning.
# Every key is optional. The values here are exactly rig::DefaultControlSetup's (checked by
# tests/rig/config_test.cpp); the robot-specific values it derives from the rig are left to
# it: the IK elbow branch (the robot's working configuration), the feedforward input centres
# ff_centres (the joint angles at the arm's rest posture) and voltage_limit (the drive's).
# Joint feedback gains: P = u_scale / e_scale, D = u_scale / de_scale, i.e. joint 1
# 300 V/rad and 2.8 V·s/rad, joint 2 140 V/rad and 1.15 V·s/rad (see sim_run.cpp).
#
# Shortcuts: fhc-capture --coordinator none|crisp|fuzzy|predictive  --epsilon MM
robot1:  # controller of robot 1 (forearm)
  imc:  # Cartesian internal model controller (imc.h)
    lambda: 0.03  # [s] range [1e-04, 10] (optional) IMC filter time constant λ
    model_tau: 0.02  # [s] range [1e-04, 10] (optional) initial forward-model time constant τ_m
    model_tau_min: 0.005  # [s] range [1e-04, 10] (optional) lower bound of τ_m
    model_tau_max: 0.2  # [s] range [1e-04, 10] (optional) upper bound of τ_m
    adapt_rate: 0  # [1] range [0, 100] (optional) normalised gradient step for τ_m (0 = fixed model)
    max_correction: 0.02  # [m] range [0, 1] (optional) bound on |δc| per axis
  joint1:  # neuro-fuzzy controller of joint 1
    feedback:  # fuzzy PD(+I) feedback (fuzzy_pd.h)
      e_scale: 0.08  # [rad] range [1e-06, 10] (optional) error at which e_n = 1 (P gain = u_scale / e_scale)
      de_scale: 8.571428571428571  # [rad/s] range [1e-06, 1000] (optional) error rate at which d_n = 1 (D gain = u_scale / de_scale)
      u_scale: 24  # [V] range [0.001, 1000] (optional) output at full-scale rule consequent
      k_i: 0  # [V/(rad·s)] range [0, 1e+06] (optional) integral gain (0 = fuzzy PD)
      i_limit: 2  # [V] range [0, 1000] (optional) integral bound
    learning:  # Takagi–Sugeno feedforward learning
      rate: 0.02  # [1] range [0, 10] (optional) FEL learning rate η
      momentum: 0.5  # [1] range [0, 0.999] (optional) momentum β
      max_step: 0.05  # [V] range [0, 100] (optional) bound per parameter per tick
      output_limit: 12  # [V] range [0, 1000] (optional) feedforward output clip
      enabled: true  # (optional) false: weights frozen
    ff_scales: [0.8, 1, 4]  # range [1e-06, 1000] (optional) network input half-widths (q_d [rad], q̇_d [rad/s], q̈_d [rad/s²])
    ff_sigma: 0.6  # [1] range [0.001, 10] (optional) Gaussian width, normalised units
    rate_filter_tau: 0.004  # [s] range [0, 1] (optional) low-pass time constant of the joint rate estimate
  joint2:  # neuro-fuzzy controller of joint 2
    feedback:  # fuzzy PD(+I) feedback (fuzzy_pd.h)
      e_scale: 0.17142857142857143  # [rad] range [1e-06, 10] (optional) error at which e_n = 1 (P gain = u_scale / e_scale)
      de_scale: 20.869565217391305  # [rad/s] range [1e-06, 1000] (optional) error rate at which d_n = 1 (D gain = u_scale / de_scale)
      u_scale: 24  # [V] range [0.001, 1000] (optional) output at full-scale rule consequent
      k_i: 0  # [V/(rad·s)] range [0, 1e+06] (optional) integral gain (0 = fuzzy PD)
      i_limit: 2  # [V] range [0, 1000] (optional) integral bound
    learning:  # Takagi–Sugeno feedforward learning
      rate: 0.02  # [1] range [0, 10] (optional) FEL learning rate η
      momentum: 0.5  # [1] range [0, 0.999] (optional) momentum β
      max_step: 0.05  # [V] range [0, 100] (optional) bound per parameter per tick
      output_limit: 12  # [V] range [0, 1000] (optional) feedforward output clip
      enabled: true  # (optional) false: weights frozen
    ff_scales: [0.8, 1, 4]  # range [1e-06, 1000] (optional) network input half-widths (q_d [rad], q̇_d [rad/s], q̈_d [rad/s²])
    ff_sigma: 0.6  # [1] range [0.001, 10] (optional) Gaussian width, normalised units
    rate_filter_tau: 0.004  # [s] range [0, 1] (optional) low-pass time constant of the joint rate estimate
  cartesian_loop: true  # (optional) false: bypass the IMC (joint control alone)
robot2:  # controller of robot 2 (upper arm)
  imc:  # Cartesian internal model controller (imc.h)
    lambda: 0.03  # [s] range [1e-04, 10] (optional) IMC filter time constant λ
    model_tau: 0.02  # [s] range [1e-04, 10] (optional) initial forward-model time constant τ_m
    model_tau_min: 0.005  # [s] range [1e-04, 10] (optional) lower bound of τ_m
    model_tau_max: 0.2  # [s] range [1e-04, 10] (optional) upper bound of τ_m
    adapt_rate: 0  # [1] range [0, 100] (optional) normalised gradient step for τ_m (0 = fixed model)
    max_correction: 0.02  # [m] range [0, 1] (optional) bound on |δc| per axis
  joint1:  # neuro-fuzzy controller of joint 1
    feedback:  # fuzzy PD(+I) feedback (fuzzy_pd.h)
      e_scale: 0.08  # [rad] range [1e-06, 10] (optional) error at which e_n = 1 (P gain = u_scale / e_scale)
      de_scale: 8.571428571428571  # [rad/s] range [1e-06, 1000] (optional) error rate at which d_n = 1 (D gain = u_scale / de_scale)
      u_scale: 24  # [V] range [0.001, 1000] (optional) output at full-scale rule consequent
      k_i: 0  # [V/(rad·s)] range [0, 1e+06] (optional) integral gain (0 = fuzzy PD)
      i_limit: 2  # [V] range [0, 1000] (optional) integral bound
    learning:  # Takagi–Sugeno feedforward learning
      rate: 0.02  # [1] range [0, 10] (optional) FEL learning rate η
      momentum: 0.5  # [1] range [0, 0.999] (optional) momentum β
      max_step: 0.05  # [V] range [0, 100] (optional) bound per parameter per tick
      output_limit: 12  # [V] range [0, 1000] (optional) feedforward output clip
      enabled: true  # (optional) false: weights frozen
    ff_scales: [0.8, 1, 4]  # range [1e-06, 1000] (optional) network input half-widths (q_d [rad], q̇_d [rad/s], q̈_d [rad/s²])
    ff_sigma: 0.6  # [1] range [0.001, 10] (optional) Gaussian width, normalised units
    rate_filter_tau: 0.004  # [s] range [0, 1] (optional) low-pass time constant of the joint rate estimate
  joint2:  # neuro-fuzzy controller of joint 2
    feedback:  # fuzzy PD(+I) feedback (fuzzy_pd.h)
      e_scale: 0.17142857142857143  # [rad] range [1e-06, 10] (optional) error at which e_n = 1 (P gain = u_scale / e_scale)
      de_scale: 20.869565217391305  # [rad/s] range [1e-06, 1000] (optional) error rate at which d_n = 1 (D gain = u_scale / de_scale)
      u_scale: 24  # [V] range [0.001, 1000] (optional) output at full-scale rule consequent
      k_i: 0  # [V/(rad·s)] range [0, 1e+06] (optional) integral gain (0 = fuzzy PD)
      i_limit: 2  # [V] range [0, 1000] (optional) integral bound
    learning:  # Takagi–Sugeno feedforward learning
      rate: 0.02  # [1] range [0, 10] (optional) FEL learning rate η
      momentum: 0.5  # [1] range [0, 0.999] (optional) momentum β
      max_step: 0.05  # [V] range [0, 100] (optional) bound per parameter per tick
      output_limit: 12  # [V] range [0, 1000] (optional) feedforward output clip
      enabled: true  # (optional) false: weights frozen
    ff_scales: [0.8, 1, 4]  # range [1e-06, 1000] (optional) network input half-widths (q_d [rad], q̇_d [rad/s], q̈_d [rad/s²])
    ff_sigma: 0.6  # [1] range [0.001, 10] (optional) Gaussian width, normalised units
    rate_filter_tau: 0.004  # [s] range [0, 1] (optional) low-pass time constant of the joint rate estimate
  cartesian_loop: true  # (optional) false: bypass the IMC (joint control alone)
coordinator:  # the coordinator (paper §3–4, params.h)
  type: fuzzy  # one of none|crisp|fuzzy|predictive (optional) none: independent controllers; crisp: Table 1; fuzzy: Table 2 (paper §3–4); predictive: fhc's non-ringing coordinator (predictive_coordinator.h)
  epsilon: 0.003  # [m] range [5e-05, 0.05] (optional) tolerance ε on |e_A| (eq. 5), the therapist's; 3 mm in the paper (§5)
  release_ratio: 0.5  # [1] range [0, 1] (optional) h: the switch releases at |e_A| <= h·ε
  zero_band: 5e-04  # [m] range [0, 0.1] (optional) δ: |e_i| <= δ is 'zero' (Table 1) / fully Z (Table 2)
  error_slope: 0.001  # [m] range [1e-06, 0.1] (optional) width of the fuzzy e_i transitions beyond ±δ
  band_slope: 0.003  # [m] range [1e-06, 0.1] (optional) w: decaying slope of e_A's Z outside the band (Fig. 5)
  r_max: 0.003  # [m] range [1e-06, 0.1] (optional) R_max: peak of the output sets N/P (Fig. 6)
  output_width: 0.003  # [m] range [1e-06, 0.1] (optional) half-width of the output triangles
  predictive:  # the predictive coordinator (type predictive; predictive_coordinator.h)
    lookahead: 0.04  # [s] range [0, 1] (optional) T: the prediction looks T ahead, ê = e_A + T·de_A/dt
    rate_filter_tau: 0.005  # [s] range [1e-04, 1] (optional) τ_r: time constant of the e_A rate estimator (> the control period)
    engage_ratio: 0.5  # [1] range [0.05, 1] (optional) κ: engage when |ê| >= κ·ε
    release_ratio: 0.2  # [1] range [0, 1] (optional) h_p: release once |e_A| and |ê| stayed <= h_p·ε for the dwell (h_p < κ)
    dwell: 0.1  # [s] range [0, 10] (optional) T_d: how long the release condition must hold
    gain: 4  # [1] range [0, 100] (optional) K: wanted shift of e_A = −K·ê while engaged
    response_time: 0.02  # [s] range [1e-04, 10] (optional) τ_c: time constant of the shift at the cuffs (after the lead)
    lead: 1  # [1] range [0, 2] (optional) ℓ: fraction of each robot's IMC lag λ the output's lead cancels
    fade: 0.05  # [s] range [1e-04, 10] (optional) τ_f: after release the shift decays with this time constant
    r_limit: 0.01  # [m] range [1e-06, 0.1] (optional) R_lim: bound on each robot's |R_i|
    share_floor: 0  # [m] range [0, 0.1] (optional) β: floor of each robot's share of the error in the split
    disturbance_gain: 0.3  # [1] range [0, 0.95] (optional) g: weight of the disturbance estimate d̂ = e_A − (z_1 − z_2) fed forward while engaged
