#include "fhc/ident/validation.h"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "fhc/core/status.h"
#include "fhc/ident/output_error.h"
#include "fhc/ident/simulate.h"

namespace fhc::ident {
namespace {

// q(t) ≈ a + b·t + c·t² over the first samples of a window: a and b seed the start state.
JointState<double> QuadraticStart(const RobotSeries& data, std::size_t begin, std::size_t n) {
  Eigen::MatrixXd a(static_cast<Eigen::Index>(n), 3);
  Eigen::MatrixXd y(static_cast<Eigen::Index>(n), 2);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * data.period;
    const auto r = static_cast<Eigen::Index>(i);
    a.row(r) << 1.0, t, t * t;
    y.row(r) = data.q[begin + i].transpose();
  }
  const Eigen::MatrixXd c = a.colPivHouseholderQr().solve(y);
  JointState<double> x;
  x.q = c.row(0).transpose();
  x.qd = c.row(1).transpose();
  return x;
}

// The start state that best explains the window's first 100 ms through the model itself
// (θ held fixed): the usual initial-state estimate of a simulation-error validation. It
// leaves a start error of ≈ σ_q/√100 instead of the ≈ 0.6·σ_q of a polynomial fit, which
// the integrating joints would otherwise carry through the whole window as an offset.
JointState<double> StartState(const RobotSeries& data, std::size_t begin, ParamVector theta,
                              const RobotStructure& structure, int substeps, double sigma) {
  const JointState<double> seed = QuadraticStart(data, begin, 30);
  std::array<double, 4> x0 = {seed.q(0), seed.q(1), seed.qd(0), seed.qd(1)};
  const auto n = std::min<std::size_t>(data.size() - begin,
                                       static_cast<std::size_t>(std::round(0.1 / data.period)));
  ceres::Problem problem;
  problem.AddResidualBlock(SegmentError::Create(&data, begin, n, &structure, substeps, sigma),
                           nullptr, theta.data(), x0.data());
  problem.SetParameterBlockConstant(theta.data());
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = 20;
  o.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  JointState<double> x;
  x.q = model::Vector2(x0[0], x0[1]);
  x.qd = model::Vector2(x0[2], x0[3]);
  x.current =
      HeldCurrent(ToRobotModel(theta, structure), data.u[begin > 0 ? begin - 1 : begin], x.qd);
  return x;
}

}  // namespace

std::vector<model::Vector2> FreeRun(const RobotSeries& data, const ParamVector& theta,
                                    const RobotStructure& structure, double noise_sigma,
                                    double window, int substeps) {
  const auto len = static_cast<std::size_t>(std::round(window / data.period));
  if (len < 40 || data.size() < len) {
    throw Error(ExitCode::kDataError, "validation: " + std::to_string(data.duration()) +
                                          " s of held-out data is shorter than one " +
                                          std::to_string(window) + " s free-run window");
  }
  const model::RobotModel m = ToRobotModel(theta, structure);
  const JointIntegrator integrator(structure, data.period, substeps);
  std::vector<model::Vector2> q;
  q.reserve(data.size() / len * len);
  for (std::size_t begin = 0; begin + len <= data.size(); begin += len) {
    JointState<double> x = StartState(data, begin, theta, structure, substeps, noise_sigma);
    for (std::size_t i = 0; i < len; ++i) {
      q.push_back(x.q);
      StepJoints(m, data.u[begin + i], integrator, x);
    }
  }
  return q;
}

ValidationReport Validate(const RobotSeries& data, const ParamVector& theta,
                          const RobotStructure& structure, const model::ScaraGeometry& geometry,
                          double noise_sigma, double window, int substeps) {
  const std::vector<model::Vector2> sim =
      FreeRun(data, theta, structure, noise_sigma, window, substeps);
  ValidationReport r;
  r.window = window;
  r.noise_floor = noise_sigma;
  std::array<double, 2> err2{}, mean{}, var{};
  double mm2 = 0.0, floor_mm2 = 0.0;
  std::size_t count = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    for (int j = 0; j < 2; ++j) mean[j] += data.q[k](j);
  }
  for (int j = 0; j < 2; ++j) mean[j] /= static_cast<double>(data.size());
  for (std::size_t k = 0; k < sim.size(); ++k) {
    const model::Vector2 e = sim[k] - data.q[k];
    for (int j = 0; j < 2; ++j) {
      err2[j] += e(j) * e(j);
      const double d = data.q[k](j) - mean[j];
      var[j] += d * d;
    }
    const model::Vector2 dx =
        model::ForwardKinematics(geometry, sim[k]) - model::ForwardKinematics(geometry, data.q[k]);
    mm2 += dx.squaredNorm();
    floor_mm2 += model::Jacobian(geometry, data.q[k]).squaredNorm() * noise_sigma * noise_sigma;
    ++count;
  }
  r.samples = count;
  const double n = static_cast<double>(count);
  for (int j = 0; j < 2; ++j) {
    r.free_run_rms_joint[j] = std::sqrt(err2[j] / n);
    r.nrmse_fit_percent[j] = 100.0 * (1.0 - std::sqrt(err2[j] / var[j]));
  }
  r.free_run_rms = std::sqrt((err2[0] + err2[1]) / (2.0 * n));
  r.free_run_rms_mm = 1e3 * std::sqrt(mm2 / n);
  r.noise_floor_mm = 1e3 * std::sqrt(floor_mm2 / n);
  return r;
}

}  // namespace fhc::ident
