// The config schema of lib/control: the joint controllers, the Cartesian IMC and the arm waypoints
// of an exercise. One Visit function per parameter struct, in the struct's namespace (the binder,
// lib/config/binder.h, finds it by argument-dependent lookup), so reading configs/*.yaml with
// validation, writing the resolved config into session.yaml and generating the annotated shipped
// files all come from one field list. Every number is SI; a file may write it in any unit that
// converts ("3 mm", "55 deg"). Every key is optional: the C++ defaults are the single source of
// truth. Only the field attributes are needed here (fhc/config/field.h: no YAML, no Eigen
// dependency).
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

#include "fhc/config/field.h"
#include "fhc/control/joint_controller.h"
#include "fhc/control/robot_controller.h"
#include "fhc/control/trajectory.h"

namespace fhc::control {

template <class V>
void Visit(V& v, FuzzyPdParams& p) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("e_scale", p.e_scale, Unit("rad"), Range(1e-6, 10), kOptional,
          "error at which e_n = 1 (P gain = u_scale / e_scale)");
  v.Field("de_scale", p.de_scale, Unit("rad/s"), Range(1e-6, 1e3), kOptional,
          "error rate at which d_n = 1 (D gain = u_scale / de_scale)");
  v.Field("u_scale", p.u_scale, Unit("V"), Range(1e-3, 1e3), kOptional,
          "output at full-scale rule consequent");
  v.Field("k_i", p.k_i, Unit("V/(rad·s)"), Range(0, 1e6), kOptional,
          "integral gain (0 = fuzzy PD)");
  v.Field("i_limit", p.i_limit, Unit("V"), Range(0, 1e3), kOptional, "integral bound");
}

template <class V>
void Visit(V& v, TsLearning& p) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("rate", p.rate, Unit("1"), Range(0, 10), kOptional, "FEL learning rate η");
  v.Field("momentum", p.momentum, Unit("1"), Range(0, 0.999), kOptional, "momentum β");
  v.Field("max_step", p.max_step, Unit("V"), Range(0, 100), kOptional,
          "bound per parameter per tick");
  v.Field("output_limit", p.output_limit, Unit("V"), Range(0, 1e3), kOptional,
          "feedforward output clip");
  v.Field("enabled", p.enabled, kOptional, "false: weights frozen");
}

template <class V>
void Visit(V& v, JointControllerParams& p) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Section("feedback", p.feedback, kOptional, "fuzzy PD(+I) feedback (fuzzy_pd.h)");
  v.Section("learning", p.learning, kOptional, "Takagi–Sugeno feedforward learning");
  v.Field("ff_centres", p.ff_centres, Range(-1e3, 1e3), kOptional,
          "network input centres (q_d [rad], q̇_d [rad/s], q̈_d [rad/s²]); "
          "default: the joint angle at the arm's rest posture");
  v.Field("ff_scales", p.ff_scales, Range(1e-6, 1e3), kOptional,
          "network input half-widths (q_d [rad], q̇_d [rad/s], q̈_d [rad/s²])");
  v.Field("ff_sigma", p.ff_sigma, Unit("1"), Range(1e-3, 10), kOptional,
          "Gaussian width, normalised units");
  v.Field("rate_filter_tau", p.rate_filter_tau, Unit("s"), Range(0, 1), kOptional,
          "low-pass time constant of the joint rate estimate");
  v.Field("voltage_limit", p.voltage_limit, Unit("V"), Range(0.1, 1e3), kOptional,
          "command range; default: the drive's voltage_limit");
}

template <class V>
void Visit(V& v, ImcParams& p) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("lambda", p.lambda, Unit("s"), Range(1e-4, 10), kOptional, "IMC filter time constant λ");
  v.Field("model_tau", p.model_tau, Unit("s"), Range(1e-4, 10), kOptional,
          "initial forward-model time constant τ_m");
  v.Field("model_tau_min", p.model_tau_min, Unit("s"), Range(1e-4, 10), kOptional,
          "lower bound of τ_m");
  v.Field("model_tau_max", p.model_tau_max, Unit("s"), Range(1e-4, 10), kOptional,
          "upper bound of τ_m");
  v.Field("adapt_rate", p.adapt_rate, Unit("1"), Range(0, 100), kOptional,
          "normalised gradient step for τ_m (0 = fixed model)");
  v.Field("max_correction", p.max_correction, Unit("m"), Range(0, 1), kOptional,
          "bound on |δc| per axis");
  v.Check(p.model_tau_min <= p.model_tau && p.model_tau <= p.model_tau_max,
          "need model_tau_min <= model_tau <= model_tau_max");
}

template <class V>
void Visit(V& v, RobotControllerParams& p) {
  using config::kOptional;
  v.Section("imc", p.imc, kOptional, "Cartesian internal model controller (imc.h)");
  v.Section("joint1", p.joints[0], kOptional, "neuro-fuzzy controller of joint 1");
  v.Section("joint2", p.joints[1], kOptional, "neuro-fuzzy controller of joint 2");
  v.Field("elbow", p.elbow, kOptional, "IK branch; default: the robot's working configuration");
  v.Field("cartesian_loop", p.cartesian_loop, kOptional,
          "false: bypass the IMC (joint control alone)");
}

template <class V>
void Visit(V& v, ArmWaypoint& w) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("angles", w.angles, Unit("rad"), Range(-7, 7), "arm [shoulder, elbow] angles");
  v.Field("move_time", w.move_time, Unit("s"), Range(0, 1e4), kOptional,
          "minimum-jerk move from the previous waypoint (ignored on the first)");
  v.Field("dwell_time", w.dwell_time, Unit("s"), Range(0, 1e4), kOptional, "rest here afterwards");
}

}  // namespace fhc::control
