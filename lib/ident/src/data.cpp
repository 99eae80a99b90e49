#include "fhc/ident/data.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "fhc/core/status.h"

namespace fhc::ident {
namespace {

[[noreturn]] void Refuse(const std::string& message) { throw Error(ExitCode::kDataError, message); }

std::string Column(int robot, const char* name, int joint) {
  return "r" + std::to_string(robot + 1) + "_" + name + std::to_string(joint + 1);
}

}  // namespace

RobotSeriesBuilder::RobotSeriesBuilder(std::vector<int> robots, bool with_truth,
                                       std::size_t expected_rows)
    : robots_(std::move(robots)), with_truth_(with_truth) {
  for (const int robot : robots_) {
    if (robot < 0 || robot > 1) {
      throw Error(ExitCode::kSoftware, "ExtractRobotSeries: robot index " + std::to_string(robot));
    }
    RobotSeries& s = series_.emplace_back();
    s.robot = robot;
    s.q.reserve(expected_rows);
    s.u.reserve(expected_rows);
    if (with_truth_) s.q_true.reserve(expected_rows);
  }
  t_.reserve(expected_rows);
}

void RobotSeriesBuilder::Add(std::span<const session::TickRecord> records) {
  for (const session::TickRecord& rec : records) {
    const std::size_t k = t_.size();
    t_.push_back(rec.t);
    for (RobotSeries& s : series_) {
      const int robot = s.robot;
      const session::RobotRecord& r = rec.robot[robot];
      if (first_problem_.empty()) {
        for (int j = 0; j < 2 && first_problem_.empty(); ++j) {
          const std::pair<const char*, double> checks[] = {{"q", r.q[j]}, {"u", r.u[j]}};
          for (const auto& [name, value] : checks) {
            if (!std::isfinite(value)) {
              std::ostringstream msg;
              msg << "column " << Column(robot, name, j) << ": row " << k << " (t = " << rec.t
                  << " s) is " << value << "; identification needs finite angles and commands";
              first_problem_ = msg.str();
              break;
            }
          }
        }
      }
      s.q.emplace_back(r.q[0], r.q[1]);
      s.u.emplace_back(r.u[0], r.u[1]);
      if (with_truth_) {
        const auto& tq = rec.truth.q[robot];
        if (first_problem_.empty() && (!std::isfinite(tq[0]) || !std::isfinite(tq[1]))) {
          first_problem_ = "column true_r" + std::to_string(robot + 1) + "_q1/q2: row " +
                           std::to_string(k) +
                           " is not finite although the session has simulated truth";
        }
        s.q_true.emplace_back(tq[0], tq[1]);
      }
    }
  }
}

std::vector<RobotSeries> RobotSeriesBuilder::Finish() {
  const std::size_t n = t_.size();
  if (n < 3) {
    Refuse("session has " + std::to_string(n) + " rows; identification needs at least " +
           std::to_string(kMinSessionSeconds) + " s of excitation");
  }
  // The period is the median spacing; every spacing must match it to 1 %, since the model
  // integrates the held commands over exactly one period per row.
  double period = 0.0;
  {
    std::vector<double> sorted(n - 1);
    for (std::size_t k = 1; k < n; ++k) sorted[k - 1] = t_[k] - t_[k - 1];
    std::nth_element(sorted.begin(),
                     sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    period = sorted[sorted.size() / 2];
  }
  if (!(period > 0.0) || !std::isfinite(period)) {
    Refuse("session time stamps do not increase (median spacing " + std::to_string(period) + " s)");
  }
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double dt = t_[k + 1] - t_[k];
    if (!(std::abs(dt - period) <= 0.01 * period)) {
      std::ostringstream msg;
      msg << "column t: rows " << k << " and " << k + 1 << " are " << dt
          << " s apart but the control period is " << period
          << " s; identification needs a uniform tick grid (missed ticks or a merged session?)";
      Refuse(msg.str());
    }
  }
  const double duration = period * static_cast<double>(n);
  if (duration < kMinSessionSeconds) {
    std::ostringstream msg;
    msg << "session is too short: " << duration << " s (" << n
        << " rows); identification needs at least " << kMinSessionSeconds
        << " s of excitation (the shipped one runs 20 s: fhc-capture --exercise excitation "
           "--coordinator none)";
    Refuse(msg.str());
  }
  if (!first_problem_.empty()) Refuse(first_problem_);
  for (RobotSeries& s : series_) {
    s.period = period;
    s.t0 = t_.front();
  }
  std::vector<RobotSeries> out = std::move(series_);
  series_.clear();
  t_ = {};
  return out;
}

RobotSeries ExtractRobotSeries(std::span<const session::TickRecord> records, int robot,
                               bool with_truth) {
  RobotSeriesBuilder builder({robot}, with_truth, records.size());
  builder.Add(records);
  return std::move(builder.Finish().front());
}

RobotSeries SplitOff(RobotSeries& series, std::size_t at) {
  RobotSeries tail = Slice(series, at, series.size());
  // Capacity is kept: shrinking would copy the first part.
  series.q.resize(at);
  series.u.resize(at);
  if (!series.q_true.empty()) series.q_true.resize(at);
  return tail;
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
