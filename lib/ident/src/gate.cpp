#include "fhc/ident/gate.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "fhc/ident/excitation.h"
#include "fhc/model/scara_dynamics.h"

namespace fhc::ident {
namespace {

std::string RobotName(int robot) { return "robot " + std::to_string(robot + 1); }

// The external-torque refusals: the model has no arm and no load events.
void LoadProblems(const RobotSeries& s, const SessionLoad& load, std::vector<std::string>& out) {
  if (!load.known) return;
  if (load.arm_attached) {
    out.push_back(RobotName(s.robot) +
                  ": the arm was attached during the recording (session config: arm_attached "
                  "true): its torques on the robot are not in the identified model");
  }
  if (!load.load_event_times.empty()) {
    std::ostringstream msg;
    msg << RobotName(s.robot) << ": " << load.load_event_times.size()
        << " load event(s) inside the recorded span (first at t = " << load.load_event_times[0]
        << " s): an external torque the identified model does not have";
    out.push_back(msg.str());
  }
}

// Sweeps, stillness and saturation of the logged motion and commands.
void MotionProblems(const RobotSeries& s, const model::RobotParams& robot, const GateOptions& o,
                    std::vector<std::string>& out) {
  std::array<double, 2> sweep{}, saturated{};
  for (int j = 0; j < 2; ++j) {
    double lo = s.q[0](j), hi = s.q[0](j);
    std::size_t at_limit = 0;
    const double limit = robot.drive[j].voltage_limit;
    for (std::size_t k = 0; k < s.size(); ++k) {
      lo = std::min(lo, s.q[k](j));
      hi = std::max(hi, s.q[k](j));
      if (std::abs(s.u[k](j)) >= 0.99 * limit) ++at_limit;
    }
    sweep[j] = hi - lo;
    saturated[j] = static_cast<double>(at_limit) / static_cast<double>(s.size());
  }
  std::ostringstream msg;
  msg << std::setprecision(3);
  if (sweep[0] < o.min_still_sweep && sweep[1] < o.min_still_sweep) {
    msg << RobotName(s.robot) << " was still: its joints swept " << sweep[0] << " and " << sweep[1]
        << " rad (a moving robot sweeps at least " << o.min_still_sweep
        << " rad); fit only the other robot with --robot, or record an excitation";
    out.push_back(msg.str());
    return;
  }
  for (int j = 0; j < 2; ++j) {
    if (sweep[j] < kMinAmplitude) {
      msg.str("");
      msg << RobotName(s.robot) << ": insufficient excitation: joint " << j + 1 << " swept only "
          << sweep[j] << " rad (at least " << kMinAmplitude
          << " rad is needed to separate the inertias; the shipped excitation sweeps 1.4 / 2 rad)";
      out.push_back(msg.str());
    }
    if (saturated[j] > o.max_saturation_share) {
      msg.str("");
      msg << RobotName(s.robot) << ": joint " << j + 1 << " command at the "
          << robot.drive[j].voltage_limit << " V limit in " << 100.0 * saturated[j]
          << " % of the samples (at most " << 100.0 * o.max_saturation_share
          << " % allowed): the amplifier's output is not the logged command";
      out.push_back(msg.str());
    }
  }
}

}  // namespace

std::vector<std::string> PreFitProblems(const RobotSeries& logged, const model::RigParams& rig,
                                        const SessionLoad& load, const GateOptions& options) {
  std::vector<std::string> out;
  LoadProblems(logged, load, out);
  MotionProblems(logged, rig.robot[logged.robot], options, out);
  return out;
}

double MinMassEigenvalue(const RobotFit& fit, const model::ScaraGeometry& geometry) {
  const model::RobotModel m = ToRobotModel(fit.estimate, fit.structure);
  double worst = std::numeric_limits<double>::infinity();
  constexpr int kSteps = 256;
  for (int i = 0; i <= kSteps; ++i) {
    const double q2 = geometry.q_min(1) +
                      (geometry.q_max(1) - geometry.q_min(1)) * i / static_cast<double>(kSteps);
    const model::Matrix2 mass = model::MassMatrix(m.inertia, std::cos(q2));
    // Smallest eigenvalue of a symmetric 2×2: mean − √(half-difference² + off-diagonal²).
    const double mean = 0.5 * (mass(0, 0) + mass(1, 1));
    const double half = 0.5 * (mass(0, 0) - mass(1, 1));
    worst = std::min(worst, mean - std::hypot(half, mass(0, 1)));
  }
  return worst;
}

std::vector<std::string> PostFitProblems(const RobotFit& f, const model::ScaraGeometry& geometry,
                                         const GateOptions& o) {
  std::vector<std::string> out;
  const std::string who = RobotName(f.robot) + ": ";
  std::ostringstream msg;
  msg << std::setprecision(4);
  if (f.oe && !f.oe->covariance_ok) {
    out.push_back(who +
                  "the covariance of the estimate could not be computed (rank-deficient "
                  "Jacobian): no σ is available");
  }
  std::string bound, outside;
  for (int p = 0; p < kNumParams; ++p) {
    const ParamInfo& info = ParamTable()[p];
    const std::string name(info.name);
    if (f.at_bound[p]) bound += (bound.empty() ? "" : ", ") + name;
    // Equation error is unconstrained: its estimate may leave the physical range.
    if (!f.fixed[p] && !(f.estimate[p] >= info.lower && f.estimate[p] <= info.upper)) {
      outside += (outside.empty() ? "" : ", ") + name;
    }
  }
  if (!bound.empty()) out.push_back(who + "parameters on their physical bounds: " + bound);
  if (!outside.empty()) out.push_back(who + "parameters outside their physical range: " + outside);
  const double ratio = f.validation.ratio();
  if (!std::isfinite(f.validation.free_run_rms)) {
    out.push_back(who + "the held-out free run is not finite: the fitted model diverges");
  } else if (!(ratio <= o.max_validation_ratio)) {
    msg << who << "held-out free run " << 1e3 * f.validation.free_run_rms << " mrad RMS is "
        << ratio << "x the noise floor (at most " << o.max_validation_ratio << "x accepted)";
    out.push_back(msg.str());
  }
  for (const Correlation& c : f.correlations) {
    if (!(std::abs(c.r) <= o.max_correlation)) {
      msg.str("");
      msg << who << "parameters " << ParamTable()[c.a].name << " and " << ParamTable()[c.b].name
          << " are correlated with r = " << c.r << " (|r| at most " << o.max_correlation
          << "): the data do not separate them";
      out.push_back(msg.str());
    }
  }
  const double lambda = MinMassEigenvalue(f, geometry);
  if (!(lambda > 0.0)) {
    msg.str("");
    msg << who << "non-physical model: the mass matrix is not positive definite over the joint-2 "
        << "range (smallest eigenvalue " << lambda << " kg*m^2)";
    out.push_back(msg.str());
  }
  return out;
}

}  // namespace fhc::ident
