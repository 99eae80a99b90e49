#include "fhc/ident/equation_error.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

#include "fhc/core/status.h"
#include "fhc/ident/filter.h"
#include "fhc/model/drive.h"

namespace fhc::ident {
namespace {

// Linear unknowns θ' (equation_error.h).
enum Lin : int {
  kLP1,
  kLP2,
  kLP3,
  kLJr2,
  kLD1,
  kLD2,
  kLTc1,
  kLTc2,
  kLK1,
  kLK2,
  kLA1,
  kLA2,
  kNumLin
};
constexpr int LinD(int j) { return kLD1 + j; }
constexpr int LinTc(int j) { return kLTc1 + j; }
constexpr int LinK(int j) { return kLK1 + j; }
constexpr int LinA(int j) { return kLA1 + j; }

// Joint-side signals at the middle of hold interval k (from the filtered angles).
struct Midpoint {
  model::Vector2 q, qd, qdd, u;
};

// col[j][l]: regressor of linear unknown l in joint j's equation, over all midpoints.
using Columns = std::array<std::array<std::vector<double>, kNumLin>, 2>;
using KnownLin = std::array<std::optional<double>, kNumLin>;
using LinVector = std::array<double, kNumLin>;

// Rows of joint j need |q̇_j| ≥ kMinSpeed: near a reversal the filtered speed's sign is
// unreliable and the Coulomb term switches within v_ε, so those samples would bias τc.
constexpr double kMinSpeed = 0.05;  // [rad/s]

std::array<std::vector<double>, 2> FilteredAngles(const RobotSeries& data, double cutoff,
                                                  double fs) {
  const std::size_t n = data.size();
  std::array<std::vector<double>, 2> qf;
  for (int j = 0; j < 2; ++j) {
    std::vector<double> x(n);
    for (std::size_t k = 0; k < n; ++k) x[k] = data.q[k](j);
    qf[j] = ZeroPhaseLowPass(x, cutoff, fs);
  }
  return qf;
}

// Midpoints k = 1 .. n − 3 (index m = k − 1).
std::vector<Midpoint> Midpoints(const RobotSeries& data, const RobotStructure& st,
                                const std::array<std::vector<double>, 2>& qf, double h) {
  const std::size_t n = data.size();
  const std::size_t m = n - 3;
  const std::array<double, 2> lag = {
      model::CurrentLagWeight(st.inductance[0], st.resistance[0], h),
      model::CurrentLagWeight(st.inductance[1], st.resistance[1], h)};
  std::vector<Midpoint> mid(m);
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t k = i + 1;
    for (int j = 0; j < 2; ++j) {
      const std::vector<double>& f = qf[j];
      mid[i].q(j) = 0.5 * (f[k] + f[k + 1]);
      mid[i].qd(j) = (f[k + 1] - f[k]) / h;
      mid[i].qdd(j) = (f[k + 2] - f[k + 1] - f[k] + f[k - 1]) / (2.0 * h * h);
      // The current's mean over the interval: it starts at the previous command's steady
      // value and relaxes with τ = L/R (0.11 ms), so a fraction w = (τ/h)(1 − e^(−h/τ)) of
      // the interval still carries u_(k−1). On captured sessions, whose controllers step the
      // command every tick, this takes equation error's worst parameter from 7.4 % to 4.8 %.
      mid[i].u(j) = (1.0 - lag[j]) * data.u[k](j) + lag[j] * data.u[k - 1](j);
    }
  }
  return mid;
}

// Rows of joint j: away from the ends (filter edge effects), both amplifiers unsaturated,
// and |q̇_j| ≥ kMinSpeed. Throws when either joint keeps fewer than 100.
std::array<std::vector<std::size_t>, 2> SelectRows(const RobotSeries& data,
                                                   const std::vector<Midpoint>& mid,
                                                   const std::array<double, 2>& u_linear,
                                                   std::size_t edge) {
  const std::size_t m = mid.size();
  std::array<std::vector<std::size_t>, 2> rows;
  for (std::size_t i = edge; i + edge < m; ++i) {
    if (std::abs(mid[i].u(0)) >= u_linear[0] || std::abs(mid[i].u(1)) >= u_linear[1]) continue;
    for (int j = 0; j < 2; ++j) {
      if (std::abs(mid[i].qd(j)) >= kMinSpeed) rows[j].push_back(i);
    }
  }
  if (std::min(rows[0].size(), rows[1].size()) < 100) {
    std::ostringstream msg;
    msg << "robot " << data.robot + 1
        << ": the data cannot identify the dynamics (unidentifiable): only " << rows[0].size()
        << " / " << rows[1].size() << " samples (joint 1 / 2) move faster than " << kMinSpeed
        << " rad/s with unsaturated drives (|u| < " << u_linear[0]
        << " V), so the regressor condition number is unbounded. Record an excitation session "
           "in which both joints move through their range (configs/exercises/excitation.yaml)";
    throw Error(ExitCode::kDataError, msg.str());
  }
  return rows;
}

// The regressor of every linear unknown at every midpoint, low-passed like the angles.
// With `with_loss`, the loss columns use the back-EMF constants `e` of the previous pass.
Columns Regressors(const std::vector<Midpoint>& mid, const RobotStructure& st,
                   const std::array<double, 2>& e, bool with_loss, double cutoff, double fs) {
  const std::size_t m = mid.size();
  Columns col;
  for (auto& row : col)
    for (auto& c : row) c.assign(m, 0.0);
  for (std::size_t i = 0; i < m; ++i) {
    const Midpoint& p = mid[i];
    const double c2 = std::cos(p.q(1)), s2 = std::sin(p.q(1));
    col[0][kLP1][i] = p.qdd(0);
    col[0][kLP2][i] = p.qdd(0) + p.qdd(1);
    col[0][kLP3][i] =
        c2 * (2.0 * p.qdd(0) + p.qdd(1)) - s2 * (2.0 * p.qd(0) * p.qd(1) + p.qd(1) * p.qd(1));
    col[1][kLP2][i] = p.qdd(0) + p.qdd(1);
    col[1][kLP3][i] = c2 * p.qdd(0) + s2 * p.qd(0) * p.qd(0);
    col[1][kLJr2][i] = p.qdd(1);
    for (int j = 0; j < 2; ++j) {
      col[j][LinD(j)][i] = p.qd(j);
      col[j][LinTc(j)][i] = model::SmoothSign(p.qd(j), st.friction_smoothing[j]);
      col[j][LinK(j)][i] = -p.u(j);
      if (with_loss) {
        const double drive = p.u(j) - e[j] * p.qd(j);  // ∝ motor current
        const double regime =
            (drive >= 0.0 ? 1.0 : -1.0) * model::SmoothSign(p.qd(j), st.speed_smoothing[j]);
        col[j][LinA(j)][i] = regime * drive;
      }
    }
  }
  for (auto& row : col)
    for (auto& c : row) c = ZeroPhaseLowPass(c, cutoff, fs);
  return col;
}

// Known linear unknowns go to the right-hand side. A fixed efficiency with a free gain
// folds its loss column into the gain's column.
KnownLin KnownUnknowns(const ParamVector& prior, const ParamMask& fixed, bool with_loss,
                       std::size_t m, Columns* col) {
  KnownLin known;
  const std::pair<int, int> simple[] = {{kLP1, kP1},    {kLP2, kP2},        {kLP3, kP3},
                                        {kLJr2, kJr2},  {kLTc1, kCoulomb1}, {kLTc2, kCoulomb2},
                                        {kLK1, kGain1}, {kLK2, kGain2}};
  for (const auto& [l, p] : simple) {
    if (fixed[p]) known[l] = prior[p];
  }
  for (int j = 0; j < 2; ++j) {
    if (!with_loss) {
      known[LinA(j)] = 0.0;
    } else if (fixed[kEfficiency1 + j]) {
      const double loss = 1.0 - prior[kEfficiency1 + j];
      if (known[LinK(j)]) {
        known[LinA(j)] = loss * *known[LinK(j)];
      } else {
        for (int r = 0; r < 2; ++r)
          for (std::size_t i = 0; i < m; ++i) (*col)[r][LinK(j)][i] += loss * (*col)[r][LinA(j)][i];
        known[LinA(j)] = 0.0;
      }
    }
  }
  return known;
}

constexpr std::array<std::array<int, 7>, 2> kRowColumns = {
    {{kLP1, kLP2, kLP3, kLD1, kLTc1, kLK1, kLA1}, {kLP2, kLP3, kLJr2, kLD2, kLTc2, kLK2, kLA2}}};

struct JointSolution {
  LinVector lin{};  // known values and the least-squares solution; 0 for unused unknowns
  double condition = 0.0;
  double residual_rms = 0.0;
};

// Joint j's equation on its own rows (the normalisation of joint 2 is explained at the
// call). The solution is meaningful only when `condition` is within the caller's limit.
JointSolution SolveJoint(int j, const Columns& col, const std::vector<std::size_t>& rows,
                         KnownLin kn, double gain_nominal, bool normalised) {
  double w = 1.0 / gain_nominal;  // torque → volts
  if (j == 1 && normalised) {
    kn[kLK2] = 1.0;
    for (int l : {kLP2, kLP3, kLJr2, kLTc2}) kn[l].reset();  // fixed values are in N·m
    w = 1.0;
  }
  std::vector<int> free_cols;
  for (int l : kRowColumns[j]) {
    if (!kn[l]) free_cols.push_back(l);
  }
  const auto nrows = static_cast<Eigen::Index>(rows.size());
  const auto ncols = static_cast<Eigen::Index>(free_cols.size());
  Eigen::MatrixXd a(nrows, ncols);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(nrows);
  for (Eigen::Index r = 0; r < nrows; ++r) {
    const std::size_t i = rows[static_cast<std::size_t>(r)];
    for (Eigen::Index c = 0; c < ncols; ++c) a(r, c) = w * col[j][free_cols[c]][i];
    for (int l : kRowColumns[j]) {
      if (kn[l] && *kn[l] != 0.0) y(r) -= w * *kn[l] * col[j][l][i];
    }
  }
  // Column scaling to unit RMS, so the condition number measures excitation, not units.
  Eigen::VectorXd scale(ncols);
  for (Eigen::Index c = 0; c < ncols; ++c) {
    scale(c) = a.col(c).norm() / std::sqrt(static_cast<double>(nrows));
  }
  JointSolution s;
  s.condition = std::numeric_limits<double>::infinity();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(ncols);
  double residual2 = y.squaredNorm();
  if ((scale.array() > 1e-12).all() && nrows > ncols) {
    // Least squares by a Householder QR of the column-scaled regressor, in place (the
    // regressor of a long session is rows × 7 doubles: a thin SVD of it kept three more such
    // copies); the condition number is that of R, whose singular values are the regressor's.
    a.array().rowwise() /= scale.transpose().array();
    Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(a);
    const Eigen::MatrixXd r = qr.matrixQR().topRows(ncols).triangularView<Eigen::Upper>();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(r);
    const Eigen::VectorXd sv = svd.singularValues();
    s.condition = sv(0) / sv(sv.size() - 1);
    if (std::isfinite(s.condition)) {
      Eigen::VectorXd qty = y;
      qty.applyOnTheLeft(qr.householderQ().transpose());
      x = r.triangularView<Eigen::Upper>().solve(qty.head(ncols)).cwiseQuotient(scale);
      residual2 = qty.tail(nrows - ncols).squaredNorm();
    }
  }
  for (int l = 0; l < kNumLin; ++l) s.lin[l] = kn[l] ? *kn[l] : 0.0;
  for (Eigen::Index c = 0; c < ncols; ++c) s.lin[free_cols[c]] = x(c);
  s.residual_rms = std::sqrt(residual2 / static_cast<double>(nrows));
  return s;
}

[[noreturn]] void ThrowIllConditioned(const RobotSeries& data, int j, double cond,
                                      double max_condition, const std::vector<Midpoint>& mid,
                                      std::size_t edge) {
  const std::size_t m = mid.size();
  std::ostringstream msg;
  msg << "robot " << data.robot + 1
      << ": the data cannot identify the dynamics (unidentifiable): the column-scaled "
         "regressor of joint "
      << j + 1 << " has condition number " << cond << " (limit " << max_condition << ")";
  for (int jj = 0; jj < 2; ++jj) {
    double v2 = 0.0;
    for (std::size_t i = edge; i + edge < m; ++i) v2 += mid[i].qd(jj) * mid[i].qd(jj);
    const double v_rms = std::sqrt(v2 / static_cast<double>(m - 2 * edge));
    msg << "; joint " << jj + 1 << " speed RMS " << v_rms << " rad/s";
  }
  msg << ". Record an excitation session in which both joints move through their range "
         "(configs/exercises/excitation.yaml)";
  throw Error(ExitCode::kDataError, msg.str());
}

// One set of linear unknowns in joint 1's torque units, with k2 from the shared inertias
// when joint 2 was normalised (see the call).
LinVector CombineJoints(const std::array<LinVector, 2>& lin_j, bool normalised) {
  LinVector lin = lin_j[0];
  double k2 = lin_j[1][kLK2];
  if (normalised) {
    const double r2 = lin_j[1][kLP2], r3 = lin_j[1][kLP3];
    k2 = (lin[kLP2] * r2 + lin[kLP3] * r3) / (r2 * r2 + r3 * r3);
  }
  const double to_torque = normalised ? k2 : 1.0;
  for (int l : {kLJr2, kLD2, kLTc2, kLA2}) lin[l] = to_torque * lin_j[1][l];
  lin[kLK2] = k2;
  return lin;
}

// θ from θ': the damping column carries b + k·e, the loss column (1 − η)·k. Updates the
// back-EMF constants `e` and efficiencies `eta` that the next pass's loss columns use.
void PhysicalParameters(const LinVector& lin, const ParamVector& prior, const ParamMask& fixed,
                        bool with_loss, std::array<double, 2>* e, std::array<double, 2>* eta,
                        ParamVector* theta) {
  ParamVector& th = *theta;
  th[kP1] = lin[kLP1];
  th[kP2] = lin[kLP2];
  th[kP3] = lin[kLP3];
  th[kJr2] = lin[kLJr2];
  for (int j = 0; j < 2; ++j) {
    const double k = lin[LinK(j)];
    th[kGain1 + j] = k;
    th[kCoulomb1 + j] = lin[LinTc(j)];
    if (fixed[kEfficiency1 + j]) {
      (*eta)[j] = prior[kEfficiency1 + j];
    } else if (with_loss) {
      (*eta)[j] = 1.0 - lin[LinA(j)] / k;
    }
    th[kEfficiency1 + j] = (*eta)[j];
    const double damping = lin[LinD(j)];
    if (fixed[kBackEmf1 + j]) {
      (*e)[j] = prior[kBackEmf1 + j];
      th[kViscous1 + j] = fixed[kViscous1 + j] ? prior[kViscous1 + j] : damping - k * (*e)[j];
    } else {
      th[kViscous1 + j] = prior[kViscous1 + j];
      (*e)[j] = (damping - th[kViscous1 + j]) / k;
    }
    th[kBackEmf1 + j] = (*e)[j];
  }
  for (int p = 0; p < kNumParams; ++p) {
    if (fixed[p]) th[p] = prior[p];
  }
}

}  // namespace

EquationErrorResult FitEquationError(const RobotSeries& data, const RobotStructure& st,
                                     const ParamVector& prior, const ParamMask& fixed,
                                     const EquationErrorOptions& o) {
  const double h = data.period;
  const double fs = 1.0 / h;
  if (!(o.cutoff > 0.0 && o.cutoff < 0.5 * fs)) {
    throw Error(ExitCode::kConfig, "equation error: cutoff must be in (0, " +
                                       std::to_string(0.5 * fs) + ") Hz, got " +
                                       std::to_string(o.cutoff));
  }
  const std::vector<Midpoint> mid = Midpoints(data, st, FilteredAngles(data, o.cutoff, fs), h);
  // Rows: away from the ends (filter edge effects) and with both amplifiers unsaturated.
  std::array<double, 2> gain_nominal{}, u_linear{};
  for (int j = 0; j < 2; ++j) {
    gain_nominal[j] = prior[kGain1 + j];
    const double amplifier = std::sqrt(prior[kGain1 + j] * st.resistance[j] / prior[kBackEmf1 + j]);
    u_linear[j] = 0.98 * st.voltage_limit[j] / amplifier;
  }
  const auto edge = static_cast<std::size_t>(std::ceil(0.3 / h));
  const std::array<std::vector<std::size_t>, 2> rows = SelectRows(data, mid, u_linear, edge);
  std::array<double, 2> e{}, eta{1.0, 1.0};
  EquationErrorResult result;
  result.rows = rows[0].size() + rows[1].size();
  const int passes = std::max(1, o.iterations);
  for (int pass = 0; pass < passes; ++pass) {
    const bool with_loss = pass > 0;
    Columns col = Regressors(mid, st, e, with_loss, o.cutoff, fs);
    const KnownLin known = KnownUnknowns(prior, fixed, with_loss, mid.size(), &col);
    // Each joint's equation is solved on its own rows. Joint 1 carries the torque scale (k1
    // known by default). Joint 2 is solved in its own volts, divided by k2 (unless k2 is
    // fixed) so that its −u2 column has the known coefficient 1: without a known column its
    // equation would be homogeneous, and the noise left in the regressors would shrink all
    // its coefficients together. k2 then follows from the shared inertias:
    // (p2, p3) from joint 1 = k2·(p2/k2, p3/k2) from joint 2, in the least-squares sense.
    const bool normalised = !known[kLK2];
    std::array<LinVector, 2> lin_j{};
    double condition = 0.0;
    for (int j = 0; j < 2; ++j) {
      const JointSolution s = SolveJoint(j, col, rows[j], known, gain_nominal[j], normalised);
      condition = std::max(condition, s.condition);
      if (!(s.condition <= o.max_condition)) {
        ThrowIllConditioned(data, j, s.condition, o.max_condition, mid, edge);
      }
      lin_j[j] = s.lin;
      result.residual_rms[j] = s.residual_rms;
    }
    result.condition_number = condition;
    PhysicalParameters(CombineJoints(lin_j, normalised), prior, fixed, with_loss, &e, &eta,
                       &result.theta);
  }
  return result;
}

}  // namespace fhc::ident
