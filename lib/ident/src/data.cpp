#include "fhc/ident/data.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "fhc/core/status.h"

namespace fhc::ident {
namespace {

[[noreturn]] void Refuse(const std::string& message) { throw Error(ExitCode::kDataError, message); }

std::string Column(int robot, const char* name, int joint) {
  return "r" + std::to_string(robot + 1) + "_" + name + std::to_string(joint + 1);
}

}  // namespace

RobotSeries ExtractRobotSeries(std::span<const session::TickRecord> records, int robot,
                               bool with_truth) {
  if (robot < 0 || robot > 1) {
    throw Error(ExitCode::kSoftware, "ExtractRobotSeries: robot index " + std::to_string(robot));
  }
  RobotSeries s;
  s.robot = robot;
  if (records.size() < 3) {
    Refuse("session has " + std::to_string(records.size()) +
           " rows; identification needs at least " + std::to_string(kMinSessionSeconds) +
           " s of excitation");
  }
  // The period is the median spacing; every spacing must match it to 1 %, since the model
  // integrates the held commands over exactly one period per row.
  std::vector<double> dt;
  dt.reserve(records.size() - 1);
  for (std::size_t k = 1; k < records.size(); ++k) dt.push_back(records[k].t - records[k - 1].t);
  std::vector<double> sorted = dt;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  s.period = sorted[sorted.size() / 2];
  if (!(s.period > 0.0) || !std::isfinite(s.period)) {
    Refuse("session time stamps do not increase (median spacing " + std::to_string(s.period) +
           " s)");
  }
  for (std::size_t k = 0; k < dt.size(); ++k) {
    if (!(std::abs(dt[k] - s.period) <= 0.01 * s.period)) {
      std::ostringstream msg;
      msg << "column t: rows " << k << " and " << k + 1 << " are " << dt[k]
          << " s apart but the control period is " << s.period
          << " s; identification needs a uniform tick grid (missed ticks or a merged session?)";
      Refuse(msg.str());
    }
  }
  const double duration = s.period * static_cast<double>(records.size());
  if (duration < kMinSessionSeconds) {
    std::ostringstream msg;
    msg << "session is too short: " << duration << " s (" << records.size()
        << " rows); identification needs at least " << kMinSessionSeconds
        << " s of excitation (the shipped one runs 20 s: fhc-capture --exercise excitation "
           "--coordinator none)";
    Refuse(msg.str());
  }
  s.t0 = records.front().t;
  s.q.reserve(records.size());
  s.u.reserve(records.size());
  if (with_truth) s.q_true.reserve(records.size());
  for (std::size_t k = 0; k < records.size(); ++k) {
    const session::RobotRecord& r = records[k].robot[robot];
    for (int j = 0; j < 2; ++j) {
      const std::pair<const char*, double> checks[] = {{"q", r.q[j]}, {"u", r.u[j]}};
      for (const auto& [name, value] : checks) {
        if (!std::isfinite(value)) {
          std::ostringstream msg;
          msg << "column " << Column(robot, name, j) << ": row " << k << " (t = " << records[k].t
              << " s) is " << value << "; identification needs finite angles and commands";
          Refuse(msg.str());
        }
      }
    }
    s.q.emplace_back(r.q[0], r.q[1]);
    s.u.emplace_back(r.u[0], r.u[1]);
    if (with_truth) {
      const auto& tq = records[k].truth.q[robot];
      if (!std::isfinite(tq[0]) || !std::isfinite(tq[1])) {
        Refuse("column true_r" + std::to_string(robot + 1) + "_q1/q2: row " + std::to_string(k) +
               " is not finite although the session has simulated truth");
      }
      s.q_true.emplace_back(tq[0], tq[1]);
    }
  }
  return s;
}

RobotSeries Slice(const RobotSeries& series, std::size_t begin, std::size_t end) {
  RobotSeries s;
  s.robot = series.robot;
  s.period = series.period;
  s.t0 = series.t0 + series.period * static_cast<double>(begin);
  s.q.assign(series.q.begin() + begin, series.q.begin() + end);
  s.u.assign(series.u.begin() + begin, series.u.begin() + end);
  if (!series.q_true.empty())
    s.q_true.assign(series.q_true.begin() + begin, series.q_true.begin() + end);
  return s;
}

RobotSeries ToDaqVolts(const RobotSeries& series, const model::RobotParams& robot) {
  RobotSeries out = series;
  for (model::Vector2& u : out.u) {
    for (int j = 0; j < 2; ++j) u(j) /= robot.drive[j].amplifier_gain;
  }
  return out;
}

}  // namespace fhc::ident
