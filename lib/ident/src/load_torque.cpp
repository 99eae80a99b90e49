#include "fhc/ident/load_torque.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "fhc/core/status.h"
#include "fhc/ident/filter.h"

namespace fhc::ident {

std::vector<model::Vector2> EstimateLoadTorque(const RobotSeries& series,
                                               const model::RobotModel& m,
                                               const LoadTorqueOptions& o) {
  const std::size_t n = series.size();
  if (n < 8) {
    throw Error(ExitCode::kDataError,
                "load torque estimate: " + std::to_string(n) + " samples, need at least 8");
  }
  const double h = series.period;
  const double fs = 1.0 / h;
  if (!(o.cutoff > 0.0 && o.cutoff < 0.5 * fs)) {
    throw Error(ExitCode::kConfig, "load torque estimate: cutoff must be in (0, " +
                                       std::to_string(0.5 * fs) + ") Hz, got " +
                                       std::to_string(o.cutoff));
  }
  std::array<std::vector<double>, 2> f;
  for (int j = 0; j < 2; ++j) {
    std::vector<double> x(n);
    for (std::size_t k = 0; k < n; ++k) x[k] = series.q[k](j);
    f[j] = ZeroPhaseLowPass(x, o.cutoff, fs);
  }
  // Midpoint kinematics of period k (spanning [t_k, t_k+1)) need f[k − 1 .. k + 2]; the
  // first and last periods take their neighbours'.
  std::vector<model::Vector2> q(n), qd(n), qdd(n);
  for (std::size_t k = 1; k + 2 < n; ++k) {
    for (int j = 0; j < 2; ++j) {
      q[k](j) = 0.5 * (f[j][k] + f[j][k + 1]);
      qd[k](j) = (f[j][k + 1] - f[j][k]) / h;
      qdd[k](j) = (f[j][k + 2] - f[j][k + 1] - f[j][k] + f[j][k - 1]) / (2.0 * h * h);
    }
  }
  for (auto* v : {&q, &qd, &qdd}) {
    (*v)[0] = (*v)[1];
    (*v)[n - 2] = (*v)[n - 3];
    (*v)[n - 1] = (*v)[n - 3];
  }
  // The drive torque follows the logged command tick by tick, while q̈ of the filtered
  // angles is the true acceleration seen through the low-pass: the drive torque goes
  // through the same filter, so both sides of the joint equation are equally smoothed.
  std::array<std::vector<double>, 2> drive;
  for (int j = 0; j < 2; ++j) {
    drive[j].resize(n);
    const model::Drive& d = m.drive[j];
    // With L > 0 the current relaxes towards (V − e·q̇)/R with τ = L/R within each period:
    // its mean over the period is i_ss + (i_0 − i_ss)·(τ/h)·(1 − e^(−h/τ)).
    const double tau_e = d.inductance > 0.0 ? d.inductance / d.resistance : 0.0;
    const double decay = tau_e > 0.0 ? std::exp(-h / tau_e) : 0.0;
    const double mean_weight = model::CurrentLagWeight(d.inductance, d.resistance, h);
    double i0 = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const double volts = model::AmplifierOutput(d, series.u[k](j));
      const double steady = model::AlgebraicCurrent(d, volts, qd[k](j));
      const double current = steady + (i0 - steady) * mean_weight;
      i0 = steady + (i0 - steady) * decay;
      drive[j][k] = model::DriveTorque(d, current, qd[k](j));
    }
    drive[j] = ZeroPhaseLowPass(drive[j], o.cutoff, fs);
  }
  std::vector<model::Vector2> tau(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double c2 = std::cos(q[k](1)), s2 = std::sin(q[k](1));
    tau[k] =
        model::MassMatrix(m.inertia, c2) * qdd[k] + model::CoriolisTorque(m.inertia, s2, qd[k]);
    for (int j = 0; j < 2; ++j) {
      model::JointFriction f = m.friction[j];
      f.smoothing_speed = std::max(f.smoothing_speed, o.friction_speed);
      tau[k](j) += model::FrictionTorque(f, qd[k](j)) - drive[j][k];
    }
  }
  return tau;
}
}  // namespace fhc::ident
