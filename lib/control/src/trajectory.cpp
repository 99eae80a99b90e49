#include "fhc/control/trajectory.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

#include "fhc/core/atomic_file.h"
#include "fhc/core/number_format.h"
#include "fhc/core/status.h"

namespace fhc::control {
namespace {

// Natural cubic spline (second derivative zero at both ends) of one coordinate.
class CubicSpline {
 public:
  CubicSpline(const std::vector<double>& t, const std::vector<double>& y) : t_(t), y_(y) {
    const std::size_t n = t.size();
    m_.assign(n, 0.0);  // second derivatives at the knots
    if (n < 3) return;
    // Tridiagonal system (Thomas algorithm) for the interior second derivatives.
    std::vector<double> c(n, 0.0), d(n, 0.0);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
      const double a = h0 / 6.0, b = (h0 + h1) / 3.0, cc = h1 / 6.0;
      const double rhs = (y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0;
      const double denom = b - a * c[i - 1];
      c[i] = cc / denom;
      d[i] = (rhs - a * d[i - 1]) / denom;
    }
    for (std::size_t i = n - 2; i >= 1; --i) {
      m_[i] = d[i] - c[i] * m_[i + 1];
      if (i == 1) break;
    }
  }

  // Value, first and second derivative at time x (clamped to the knot range). No
  // allocation: the control loop calls it every tick.
  void Eval(double x, double& value, double& first, double& second) const noexcept {
    std::size_t i = 0;
    // Knots are increasing; binary search for the interval.
    std::size_t lo = 0, hi = t_.size() - 1;
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      (t_[mid] <= x ? lo : hi) = mid;
    }
    i = lo;
    const double h = t_[i + 1] - t_[i];
    const double a = (t_[i + 1] - x) / h, b = (x - t_[i]) / h;
    value = a * y_[i] + b * y_[i + 1] +
            ((a * a * a - a) * m_[i] + (b * b * b - b) * m_[i + 1]) * h * h / 6.0;
    first = (y_[i + 1] - y_[i]) / h +
            (-(3.0 * a * a - 1.0) * m_[i] + (3.0 * b * b - 1.0) * m_[i + 1]) * h / 6.0;
    second = a * m_[i] + b * m_[i + 1];
  }

 private:
  std::vector<double> t_, y_, m_;
};

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\r')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    out.push_back(cell);
  }
  return out;
}

}  // namespace

double MinimumJerk(double tau) noexcept {
  if (tau <= 0.0) return 0.0;
  if (tau >= 1.0) return 1.0;
  const double t3 = tau * tau * tau;
  return t3 * (10.0 - 15.0 * tau + 6.0 * tau * tau);
}

struct Trajectory::Splines {
  std::vector<CubicSpline> axes;  // x1, y1, x2, y2
};

CuffTarget Trajectory::SplineAt(long k) const noexcept {
  CuffTarget c;
  const double time = k / rate_hz_;
  for (int axis = 0; axis < 4; ++axis) {
    double p = 0, v = 0, a = 0;
    spline_->axes[static_cast<std::size_t>(axis)].Eval(time, p, v, a);
    if (axis < 2) {
      c.x1[axis] = p, c.v1[axis] = v, c.a1[axis] = a;
    } else {
      c.x2[axis - 2] = p, c.v2[axis - 2] = v, c.a2[axis - 2] = a;
    }
  }
  return c;
}

void Trajectory::FinishSampling(const CuffTarget& last) {
  rest_ = last;
  rest_.v1.setZero();
  rest_.a1.setZero();
  rest_.v2.setZero();
  rest_.a2.setZero();
}

Trajectory Trajectory::FromFunction(double duration, double rate_hz,
                                    const PositionFunction& position, double constant_after) {
  if (!(duration > 0.0) || !(rate_hz > 0.0)) {
    throw Error(ExitCode::kConfig, "trajectory: duration and rate must be positive");
  }
  Trajectory traj;
  traj.rate_hz_ = rate_hz;
  const long n = static_cast<long>(std::llround(duration * rate_hz)) + 1;
  traj.ticks_ = n;
  constexpr double h = 1e-4;
  // The first tick whose stencil [t − 2h, t + 2h] lies wholly past constant_after (one
  // tick later, for the rounding of k / rate): from it on every sample is the same.
  long held = n;
  if (std::isfinite(constant_after) && constant_after >= 0.0) {
    const double first = std::ceil((constant_after + 2 * h) * rate_hz) + 1;
    if (first < static_cast<double>(n)) held = std::max(1L, static_cast<long>(first));
  }
  traj.samples_.resize(static_cast<std::size_t>(std::min(n, held + 1)));
  // Fourth-order central differences; outside [0, duration] the function is evaluated as
  // given (generators hold their end postures, so the stencil stays smooth).
  for (long k = 0; k < traj.stored(); ++k) {
    const double t = k / rate_hz;
    Eigen::Vector2d p1[5], p2[5];
    for (int s = 0; s < 5; ++s) position(t + (s - 2) * h, p1[s], p2[s]);
    CuffTarget& c = traj.samples_[static_cast<std::size_t>(k)];
    c.x1 = p1[2];
    c.x2 = p2[2];
    c.v1 = (-p1[4] + 8.0 * p1[3] - 8.0 * p1[1] + p1[0]) / (12.0 * h);
    c.v2 = (-p2[4] + 8.0 * p2[3] - 8.0 * p2[1] + p2[0]) / (12.0 * h);
    c.a1 = (-p1[4] + 16.0 * p1[3] - 30.0 * p1[2] + 16.0 * p1[1] - p1[0]) / (12.0 * h * h);
    c.a2 = (-p2[4] + 16.0 * p2[3] - 30.0 * p2[2] + 16.0 * p2[1] - p2[0]) / (12.0 * h * h);
  }
  traj.FinishSampling(traj.samples_.back());
  return traj;
}

Trajectory Trajectory::FromKnots(const std::vector<double>& t,
                                 const std::vector<Eigen::Vector2d>& x1,
                                 const std::vector<Eigen::Vector2d>& x2, double rate_hz) {
  if (t.size() != x1.size() || t.size() != x2.size()) {
    throw Error(ExitCode::kDataError, "trajectory: time and position columns differ in length");
  }
  if (t.size() < 2) throw Error(ExitCode::kDataError, "trajectory: needs at least 2 samples");
  if (!(rate_hz > 0.0)) throw Error(ExitCode::kConfig, "trajectory: rate must be positive");
  if (std::abs(t.front()) > 1e-9) {
    throw Error(ExitCode::kDataError,
                "trajectory: first sample must be at t = 0, got " + std::to_string(t.front()));
  }
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || !x1[i].allFinite() || !x2[i].allFinite()) {
      throw Error(ExitCode::kDataError,
                  "trajectory: sample " + std::to_string(i) + " is not finite");
    }
    if (i > 0 && !(t[i] > t[i - 1])) {
      throw Error(ExitCode::kDataError,
                  "trajectory: time is not strictly increasing at sample " + std::to_string(i));
    }
  }
  auto splines = std::make_shared<Splines>();
  for (int axis = 0; axis < 4; ++axis) {
    std::vector<double> y(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) y[i] = axis < 2 ? x1[i][axis] : x2[i][axis - 2];
    splines->axes.emplace_back(t, y);
  }
  Trajectory traj;
  traj.rate_hz_ = rate_hz;
  traj.ticks_ = static_cast<long>(std::floor(t.back() * rate_hz + 1e-9)) + 1;
  traj.spline_ = std::move(splines);
  traj.FinishSampling(traj.SplineAt(traj.ticks_ - 1));
  return traj;
}

namespace {

bool IsCommentLine(const std::string& line) { return !line.empty() && line[0] == '#'; }

std::string Trim(std::string_view s) {
  const std::size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const std::size_t e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

// One "# key: value" line (false for a plain comment).
bool ParseAttribute(const std::string& line, std::string& key, std::string& value) {
  const std::string body = Trim(std::string_view(line).substr(1));
  const std::size_t colon = body.find(':');
  if (colon == std::string::npos) return false;
  key = Trim(std::string_view(body).substr(0, colon));
  value = Trim(std::string_view(body).substr(colon + 1));
  return !key.empty() && key.find(' ') == std::string::npos;
}

// One data row: five finite numbers, time after the previous row's.
std::array<double, 5> ParseRow(const std::filesystem::path& path, int line_no,
                               const std::string& line, const std::vector<double>& t) {
  static const char* const kColumns[5] = {"t", "x1d", "y1d", "x2d", "y2d"};
  const std::vector<std::string> cells = SplitCsvLine(line);
  const std::string where = path.string() + ":" + std::to_string(line_no) + ": ";
  if (cells.size() != 5) {
    throw Error(ExitCode::kDataError,
                where + "expected 5 values, got " + std::to_string(cells.size()));
  }
  std::array<double, 5> v{};
  for (std::size_t i = 0; i < 5; ++i) {
    const std::string& s = cells[i];
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v[i]);
    if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v[i])) {
      throw Error(ExitCode::kDataError,
                  where + "'" + s + "' in column " + kColumns[i] + " is not a finite number");
    }
  }
  if (!t.empty() && !(v[0] > t.back())) {
    throw Error(ExitCode::kDataError,
                where + "time " + cells[0] + " is not after the previous sample");
  }
  return v;
}

}  // namespace

CuffCsvAttributes ReadCuffCsvAttributes(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(ExitCode::kNoInput, path.string() + ": cannot open trajectory file");
  CuffCsvAttributes out;
  std::string line, key, value;
  for (int line_no = 1; std::getline(in, line) && IsCommentLine(line); ++line_no) {
    if (!ParseAttribute(line, key, value)) continue;
    if (key == "arm_attached" && value != "true" && value != "false") {
      throw Error(ExitCode::kDataError, path.string() + ":" + std::to_string(line_no) +
                                            ": arm_attached must be true or false, got '" + value +
                                            "'");
    }
    out.emplace_back(key, value);
  }
  return out;
}

Trajectory Trajectory::LoadCsv(const std::filesystem::path& path, double rate_hz) {
  ReadCuffCsvAttributes(path);  // refuses a bad attribute by its line
  std::ifstream in(path);
  if (!in) throw Error(ExitCode::kNoInput, path.string() + ": cannot open trajectory file");
  std::string line;
  int line_no = 0;
  bool have_header = false;
  while (!have_header && std::getline(in, line)) {
    ++line_no;
    have_header = !IsCommentLine(line);
  }
  if (!have_header) throw Error(ExitCode::kDataError, path.string() + ": empty trajectory file");
  const std::vector<std::string> header = SplitCsvLine(line);
  const std::vector<std::string> expected = {"t", "x1d", "y1d", "x2d", "y2d"};
  if (header != expected) {
    throw Error(ExitCode::kDataError, path.string() + ":" + std::to_string(line_no) +
                                          ": header must be 't,x1d,y1d,x2d,y2d' (s, m), got '" +
                                          line + "'");
  }
  std::vector<double> t;
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<SourceRow> rows;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::array<double, 5> v = ParseRow(path, line_no, line, t);
    t.push_back(v[0]);
    x1.emplace_back(v[1], v[2]);
    x2.emplace_back(v[3], v[4]);
    rows.push_back({line_no, v[0], x1.back(), x2.back()});
  }
  try {
    Trajectory traj = FromKnots(t, x1, x2, rate_hz);
    traj.source_file_ = path;
    traj.source_rows_ = std::move(rows);
    return traj;
  } catch (const Error& e) {
    throw Error(e.code(), path.string() + ": " + e.what());
  }
}

void Trajectory::SaveCsv(const std::filesystem::path& path) const {
  std::vector<CuffCsvRow> rows;
  rows.reserve(static_cast<std::size_t>(size()));
  for (long k = 0; k < size(); ++k) {
    const CuffTarget c = At(k);
    rows.push_back({k / rate_hz_, c.x1.x(), c.x1.y(), c.x2.x(), c.x2.y()});
  }
  WriteCuffCsv(path, rows);
}

void WriteCuffCsv(const std::filesystem::path& path, std::span<const CuffCsvRow> rows,
                  const CuffCsvAttributes& attributes) {
  std::string text;
  for (const auto& [key, value] : attributes) text += "# " + key + ": " + value + '\n';
  text += "t,x1d,y1d,x2d,y2d\n";
  char buf[kMaxNumberChars];
  for (const CuffCsvRow& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      text.append(buf, AppendShortest(buf, buf + sizeof buf, row[c]));
      text += c + 1 < row.size() ? ',' : '\n';
    }
  }
  WriteFileAtomically(path, text, ExitCode::kIoError);
}

ArmJointPath::ArmJointPath(std::vector<ArmWaypoint> waypoints) : waypoints_(std::move(waypoints)) {
  if (waypoints_.size() < 2)
    throw Error(ExitCode::kConfig, "exercise path needs at least two waypoints");
  double t = waypoints_.front().dwell_time;
  start_times_.push_back(0.0);
  for (std::size_t i = 1; i < waypoints_.size(); ++i) {
    if (!(waypoints_[i].move_time > 0.0) || waypoints_[i].dwell_time < 0.0) {
      throw Error(ExitCode::kConfig, "exercise waypoint " + std::to_string(i) +
                                         ": move_time must be > 0 s and dwell_time >= 0 s");
    }
    start_times_.push_back(t);
    t += waypoints_[i].move_time + waypoints_[i].dwell_time;
  }
  duration_ = t;
}

Eigen::Vector2d ArmJointPath::AnglesAt(double t) const noexcept {
  if (t <= start_times_[1]) return waypoints_.front().angles;
  for (std::size_t i = 1; i < waypoints_.size(); ++i) {
    const double t0 = start_times_[i];
    const double t1 = t0 + waypoints_[i].move_time;
    const bool last = i + 1 == waypoints_.size();
    if (t < t1) {
      const double s = MinimumJerk((t - t0) / waypoints_[i].move_time);
      return waypoints_[i - 1].angles + s * (waypoints_[i].angles - waypoints_[i - 1].angles);
    }
    if (last || t < start_times_[i + 1]) return waypoints_[i].angles;
  }
  return waypoints_.back().angles;
}

}  // namespace fhc::control
