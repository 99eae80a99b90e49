#include "fhc/ident/fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "fhc/core/status.h"

namespace fhc::ident {

double NoiseSigma(const model::RigParams& rig, int robot) {
  double s2 = 0.0;
  for (const model::PotentiometerAdc& adc : rig.sensor[robot]) {
    const double lsb = adc.Lsb();
    s2 += lsb * lsb * (adc.noise_counts * adc.noise_counts + 1.0 / 12.0);
  }
  return std::sqrt(s2 / 2.0);
}

ParamMask ResolveFixed(const FitOptions& o, const ParamVector& nominal, ParamVector& values) {
  ParamMask fixed{};
  values = nominal;
  fixed[kGain1] = true;
  fixed[kViscous1] = fixed[kViscous2] = true;
  auto lookup = [](const std::string& name, const char* option) {
    const int p = FindParam(name);
    if (p < 0) {
      std::string valid;
      for (const ParamInfo& info : ParamTable())
        valid += (valid.empty() ? "" : ", ") + std::string(info.name);
      throw Error(ExitCode::kUsage, std::string(option) + ": unknown parameter '" + name +
                                        "' (valid: " + valid + ")");
    }
    return p;
  };
  for (const std::string& name : o.free) fixed[lookup(name, "--free")] = false;
  bool other_scale = false;
  for (const auto& [name, value] : o.fix) {
    const int p = lookup(name, "--fix");
    const ParamInfo& info = ParamTable()[p];
    if (!(value >= info.lower && value <= info.upper)) {
      std::ostringstream msg;
      msg << "--fix " << name << "=" << value << ": outside the physical range [" << info.lower
          << ", " << info.upper << "] " << info.unit;
      throw Error(ExitCode::kUsage, msg.str());
    }
    fixed[p] = true;
    values[p] = value;
    if (info.torque_scaled && p != kGain1 && p != kViscous1 && p != kViscous2) other_scale = true;
  }
  // Another torque parameter now sets the scale, so k1 becomes identifiable.
  if (other_scale && !o.fix.contains("k1")) fixed[kGain1] = false;
  return fixed;
}

RobotFit FitRobot(const RobotSeries& logged_train, const RobotSeries& logged_held_out,
                  const model::RigParams& rig, int robot, const FitOptions& o,
                  std::optional<ParamVector> truth) {
  const RobotSeries train = ToDaqVolts(logged_train, rig.robot[robot]);
  const RobotSeries held_out = ToDaqVolts(logged_held_out, rig.robot[robot]);
  RobotFit fit;
  fit.robot = robot;
  fit.method = o.method;
  fit.truth = truth;
  fit.structure = StructureOf(rig.robot[robot]);
  fit.noise_sigma = NoiseSigma(rig, robot);
  const ParamVector nominal = ParamsOf(model::MakeRobotModel(rig.robot[robot]));
  ParamVector prior;
  fit.fixed = ResolveFixed(o, nominal, prior);
  fit.ee = FitEquationError(train, fit.structure, prior, fit.fixed, o.ee);
  fit.estimate = fit.ee.theta;
  if (o.method == Method::kOutputError) {
    fit.oe = FitOutputError(train, fit.structure, fit.ee.theta, fit.fixed, fit.noise_sigma, o.oe);
    fit.estimate = fit.oe->theta;
    fit.sigma = fit.oe->sigma;
    fit.at_bound = fit.oe->at_bound;
    for (int a = 0; a < kNumParams; ++a) {
      for (int b = a + 1; b < kNumParams; ++b) {
        const double r = fit.oe->correlation(a, b);
        if (std::abs(r) > 0.9) fit.correlations.push_back({a, b, r});
      }
    }
  }
  fit.validation = Validate(held_out, fit.estimate, fit.structure, rig.robot[robot].geometry,
                            fit.noise_sigma, o.validation_window, o.oe.substeps);
  return fit;
}

std::optional<SigmaProjection> ProjectSigma(const RobotFit& fit, double target, int sessions) {
  if (!fit.oe || !(target > 0.0) || sessions < 1) return std::nullopt;
  SigmaProjection p;
  p.target = target;
  p.sessions = sessions;
  p.seconds_used = fit.oe->segments.seconds_used;
  p.max_segments = fit.oe->segments.max_segments;
  for (int k = 0; k < kNumParams; ++k) {
    if (fit.fixed[k]) continue;
    const double s = fit.sigma[k] / std::abs(fit.estimate[k]);
    if (!std::isfinite(s)) return std::nullopt;
    if (s > p.worst) p.worst = s, p.worst_param = k;
  }
  if (p.worst_param < 0 || !(p.seconds_used > 0.0)) return std::nullopt;
  const double factor = (p.worst / target) * (p.worst / target);
  p.seconds_needed = p.seconds_used * factor;
  p.sessions_needed = std::max(1, static_cast<int>(std::ceil(sessions * factor - 1e-9)));
  p.segments_needed = static_cast<std::size_t>(
      std::ceil(p.seconds_needed / fit.oe->segments.segment_seconds - 1e-9));
  return p;
}

std::string FormatSigmaProjection(const SigmaProjection& p) {
  char line[512];
  const std::string name(ParamTable()[p.worst_param].name);
  std::snprintf(line, sizeof line,
                "projection (from this fit's sigma, sigma ~ 1/sqrt(recorded seconds); not a "
                "measurement): worst sigma %.3g %% (%s) from %.4g s in %d session%s; ",
                100.0 * p.worst, name.c_str(), p.seconds_used, p.sessions,
                p.sessions == 1 ? "" : "s");
  std::string out = line;
  if (p.worst <= p.target) {
    std::snprintf(line, sizeof line, "every free parameter is already within sigma %.3g %%",
                  100.0 * p.target);
  } else {
    std::snprintf(line, sizeof line,
                  "sigma <= %.3g %% for every free parameter needs ~%.4g s, about %d such "
                  "sessions (%.3g s used of each) fitted together",
                  100.0 * p.target, p.seconds_needed, p.sessions_needed,
                  p.seconds_used / p.sessions);
  }
  out += line;
  if (p.max_segments > 0 && p.segments_needed > p.max_segments) {
    std::snprintf(line, sizeof line,
                  " (%zu segments: above the cap of %zu, fit them with --max-segments 0)",
                  p.segments_needed, p.max_segments);
    out += line;
  }
  return out;
}

std::string FormatSegmentUse(const SegmentUse& u) {
  std::ostringstream out;
  out.precision(4);
  out << "segments: " << u.total << " of " << u.segment_seconds << " s (" << u.seconds_total
      << " s): " << u.used << " used (" << u.seconds_used << " s)";
  if (u.measured) {
    out << " with " << 100.0 * u.information_used << " % of the information; " << u.uninformative
        << " skipped as uninformative (" << u.seconds_uninformative << " s, information share < "
        << u.min_information << " x the mean)";
  } else {
    out << "; information not ranked (the information matrix is singular): none skipped as "
           "uninformative";
  }
  if (u.capped > 0) {
    out << "; " << u.capped << " informative skipped by the cap of " << u.max_segments
        << " segments (" << u.seconds_capped << " s; the best of each of " << u.max_segments
        << " even stretches kept)";
  }
  return out.str();
}

std::string FormatFitTable(const RobotFit& f) {
  std::ostringstream out;
  char line[256];
  out << "robot " << f.robot + 1 << " ("
      << (f.method == Method::kOutputError ? "output error, multiple shooting" : "equation error")
      << "; regressor condition number " << f.ee.condition_number << ")\n";
  std::snprintf(line, sizeof line, "  %-5s %13s %11s %13s %8s  %-10s %s\n", "param", "estimate",
                "sigma", "truth", "error%", "unit", "note");
  out << line;
  for (int p = 0; p < kNumParams; ++p) {
    const ParamInfo& info = ParamTable()[p];
    char sigma[32] = "-", truth[32] = "-", err[32] = "-";
    if (!f.fixed[p]) {
      if (f.oe && std::isfinite(f.sigma[p])) {
        std::snprintf(sigma, sizeof sigma, "%.3g", f.sigma[p]);
      } else {
        std::snprintf(sigma, sizeof sigma, "%s", "unavailable");
      }
    }
    if (f.truth) {
      std::snprintf(truth, sizeof truth, "%.6g", (*f.truth)[p]);
      if ((*f.truth)[p] != 0.0) {
        std::snprintf(err, sizeof err, "%+.2f", 100.0 * (f.estimate[p] / (*f.truth)[p] - 1.0));
      }
    }
    std::string note = f.fixed[p] ? "fixed" : "";
    if (f.at_bound[p]) note += "AT BOUND";
    std::snprintf(line, sizeof line, "  %-5s %13.6g %11s %13s %8s  %-10s %s\n",
                  std::string(info.name).c_str(), f.estimate[p], sigma, truth, err,
                  std::string(info.unit).c_str(), note.c_str());
    out << line;
  }
  for (const Correlation& c : f.correlations) {
    out << "  correlation " << ParamTable()[c.a].name << "/" << ParamTable()[c.b].name << " = "
        << c.r << "\n";
  }
  const ValidationReport& v = f.validation;
  std::snprintf(line, sizeof line,
                "  held-out free run (%.2g s windows, %zu samples): %.3g mrad RMS (noise floor "
                "%.3g mrad, ratio %.2f), %.3g mm at the cuff (floor %.3g mm); NRMSE fit %.2f%% / "
                "%.2f%%\n",
                v.window, v.samples, 1e3 * v.free_run_rms, 1e3 * v.noise_floor, v.ratio(),
                v.free_run_rms_mm, v.noise_floor_mm, v.nrmse_fit_percent[0],
                v.nrmse_fit_percent[1]);
  out << line;
  if (f.oe) {
    out << "  output error: " << f.oe->termination << " after " << f.oe->iterations
        << " iterations\n";
    out << "  " << FormatSegmentUse(f.oe->segments) << "\n";
  }
  if (f.projection) out << "  " << FormatSigmaProjection(*f.projection) << "\n";
  if (f.problems.empty()) {
    out << "  gate: accepted\n";
  } else {
    for (const std::string& p : f.problems) out << "  gate: REJECTED: " << p << "\n";
  }
  return out.str();
}

}  // namespace fhc::ident
