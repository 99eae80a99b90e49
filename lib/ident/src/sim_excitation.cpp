#include "fhc/ident/sim_excitation.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include "fhc/control/trajectory.h"
#include "fhc/core/status.h"
#include "fhc/model/scara.h"
#include "fhc/model/sensor.h"

namespace fhc::ident {

std::array<Excitation, 2> DesignRigExcitation(const model::RigParams& rig,
                                              const ExcitationOptions& options) {
  model::RigParams detached = rig;
  detached.arm_attached = false;
  const model::RigPlant plant(detached);
  std::array<Excitation, 2> e;
  for (int r = 0; r < 2; ++r) {
    e[r] = DesignExcitation(rig.robot[r].geometry, plant.truth().q[r], options, r);
  }
  return e;
}

std::vector<session::TickRecord> RecordSimExcitation(model::RigParams rig,
                                                     const SimExcitationOptions& options) {
  rig.arm_attached = false;
  model::RigPlant plant(rig);
  const double h = rig.control_period;
  std::array<Excitation, 2> exc;
  std::array<std::array<model::AdcCalibration, 2>, 2> cal;
  std::array<std::array<double, 2>, 2> back_emf{};
  for (int r = 0; r < 2; ++r) {
    exc[r] = DesignExcitation(rig.robot[r].geometry, plant.truth().q[r], options.excitation, r);
    for (int j = 0; j < 2; ++j) {
      cal[r][j] = model::NominalCalibration(rig.sensor[r][j]);
      const model::Drive& d = rig.robot[r].drive[j];
      back_emf[r][j] = d.torque_constant * d.gear_ratio / d.amplifier_gain;
    }
  }
  const auto ticks = static_cast<std::size_t>(std::ceil(options.excitation.duration / h));
  std::vector<session::TickRecord> records(ticks);
  std::array<std::array<double, 2>, 2> prev_q{}, speed{};
  // First-order low-pass on the backward difference (5 ms): the PD's rate term would
  // otherwise amplify the ADC noise by 1/h.
  const double alpha = h / (h + 0.005);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < ticks; ++k) {
    session::TickRecord& rec = records[k];
    rec.t = static_cast<double>(k) * h;
    rec.tick = static_cast<std::int64_t>(k);
    const model::RigCounts counts = plant.ReadCounts();
    model::RigCommand command;
    for (int r = 0; r < 2; ++r) {
      session::RobotRecord& rr = rec.robot[r];
      model::Vector2 q;
      for (int j = 0; j < 2; ++j) {
        q(j) = model::CountsToAngle(cal[r][j], counts[r][j]);
        if (k == 0) prev_q[r][j] = q(j);
        speed[r][j] += alpha * ((q(j) - prev_q[r][j]) / h - speed[r][j]);
        prev_q[r][j] = q(j);
        const JointReference ref = exc[r].Evaluate(j, rec.t);
        const double u = back_emf[r][j] * ref.qd + options.kp[j] * (ref.q - q(j)) +
                         options.kd[j] * (ref.qd - speed[r][j]);
        command[r](j) = std::clamp(u, -options.command_limit, options.command_limit);
        rr.q[j] = q(j);
        rr.counts[j] = counts[r][j];
        rr.qref[j] = ref.q;
        // Logged as capture logs it: the motor volts the DAQ command asks of the amplifier.
        rr.u[j] = rig.robot[r].drive[j].amplifier_gain * command[r](j);
        rec.truth.q[r][j] = plant.truth().q[r](j);
        rec.truth.tau[r][j] = 0.0;
      }
      const model::Vector2 x = model::ForwardKinematics(rig.robot[r].geometry, q);
      rr.x = {x(0), x(1)};
      rr.xd = {nan, nan};
      rr.xref = {nan, nan};
    }
    rec.truth.arm_q = {nan, nan};
    plant.Step(command);
  }
  return records;
}

ExcitationOptions CaptureExcitationOptions() {
  ExcitationOptions o;
  o.max_speed = {1.2, 2.4};
  o.limit_margin = 0.2;
  return o;
}

void WriteExcitationCsv(const std::filesystem::path& path, const model::RigParams& rig,
                        const ExcitationOptions& options, double knot_interval,
                        const control::CuffCsvAttributes& header) {
  if (!(knot_interval > 0.0 && knot_interval <= 0.05)) {
    throw Error(ExitCode::kConfig, "excitation: knot_interval must be in (0, 0.05] s, got " +
                                       std::to_string(knot_interval));
  }
  const std::array<Excitation, 2> exc = DesignRigExcitation(rig, options);
  const auto knots = static_cast<long>(std::llround(options.duration / knot_interval));
  std::vector<control::CuffCsvRow> rows;
  rows.reserve(static_cast<std::size_t>(knots + 1));
  for (long k = 0; k <= knots; ++k) {
    const double t = std::min(options.duration, static_cast<double>(k) * knot_interval);
    control::CuffCsvRow& row = rows.emplace_back();
    row[0] = t;
    for (int r = 0; r < 2; ++r) {
      const model::Vector2 q(exc[r].Evaluate(0, t).q, exc[r].Evaluate(1, t).q);
      const model::Vector2 x = model::ForwardKinematics(rig.robot[r].geometry, q);
      row[static_cast<std::size_t>(1 + 2 * r)] = x(0);
      row[static_cast<std::size_t>(2 + 2 * r)] = x(1);
    }
  }
  // Identification runs with the arm detached: the CSV says so, so that it runs as written.
  if (header.empty()) {
    control::WriteCuffCsv(path, rows, {{"arm_attached", "false"}});
    return;
  }
  const bool detached = std::any_of(header.begin(), header.end(), [](const auto& kv) {
    return kv.first == "arm_attached" && kv.second == "false";
  });
  if (!detached) {
    throw Error(ExitCode::kSoftware, "excitation: the CSV header must say arm_attached: false");
  }
  control::WriteCuffCsv(path, rows, header);
}

}  // namespace fhc::ident
