#include "fhc/ident/excitation.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "fhc/core/status.h"
#include "fhc/core/units.h"

namespace fhc::ident {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw Error(ExitCode::kConfig, "excitation: " + what);
}

// Fade w(t): the quintic smoothstep w = τ³(10 − 15τ + 6τ²), τ = t/T, over the first T
// seconds and mirrored over the last; w, w' and w'' are continuous everywhere (w' = w'' = 0
// at both ends of the ramp), so the reference asks for no jump in acceleration. Returns
// w, w', w''.
std::array<double, 3> Fade(double t, double duration, double fade) {
  if (fade <= 0.0) return {1.0, 0.0, 0.0};
  double sign = 1.0;
  double tau = t;
  if (t > duration - fade) {
    tau = duration - t;
    sign = -1.0;  // d/dt of a mirrored ramp flips the odd derivative
  }
  if (tau >= fade) return {1.0, 0.0, 0.0};
  const double x = tau / fade;
  return {x * x * x * (10.0 - 15.0 * x + 6.0 * x * x),
          sign * 30.0 * x * x * (1.0 - x) * (1.0 - x) / fade,
          60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (fade * fade)};
}

}  // namespace

JointReference Excitation::Evaluate(int joint, double t) const noexcept {
  JointReference r;
  r.q = centre_[joint];
  if (!(t > 0.0 && t < duration_)) return r;
  double s = 0.0, sd = 0.0, sdd = 0.0;
  const auto& f = frequency_[joint];
  const auto& phi = phase_[joint];
  const auto& c = weight_[joint];
  for (std::size_t l = 0; l < f.size(); ++l) {
    const double w = 2.0 * kPi * f[l];
    const double arg = w * t + phi[l];
    const double sn = c[l] * std::sin(arg), cs = c[l] * std::cos(arg);
    s += sn / w;
    sd += cs;
    sdd -= w * sn;
  }
  const double a = scale_[joint];
  const auto [w, wd, wdd] = Fade(t, duration_, fade_);
  r.q += a * w * s;
  r.qd = a * (wd * s + w * sd);
  r.qdd = a * (wdd * s + 2.0 * wd * sd + w * sdd);
  return r;
}

int HarmonicCount(const ExcitationOptions& o, int joint) {
  int n = 0;
  for (int l = joint + 1; l * o.base_frequency <= o.max_frequency + 1e-12; l += 2) ++n;
  return n;
}

Excitation DesignExcitation(const model::ScaraGeometry& g, const model::Vector2& centre,
                            const ExcitationOptions& o, int robot) {
  Require(robot == 0 || robot == 1, "robot must be 0 or 1, got " + std::to_string(robot));
  Require(o.duration > 0.0 && std::isfinite(o.duration),
          "duration must be > 0 s, got " + std::to_string(o.duration));
  Require(o.base_frequency > 0.0,
          "base_frequency must be > 0 Hz, got " + std::to_string(o.base_frequency));
  Require(o.max_frequency >= 2.0 * o.base_frequency,
          "max_frequency must be at least 2*base_frequency (one harmonic per joint), got " +
              std::to_string(o.max_frequency) + " Hz");
  Require(o.fade >= 0.0 && 2.0 * o.fade < o.duration,
          "fade must be in [0, duration/2), got " + std::to_string(o.fade) + " s");
  Require(o.limit_margin >= 0.0,
          "limit_margin must be >= 0 rad, got " + std::to_string(o.limit_margin));
  Excitation e;
  std::array<double, 2> amplitude{};
  e.duration_ = o.duration;
  e.fade_ = o.fade;
  for (int j = 0; j < 2; ++j) {
    const std::string jn = "joint" + std::to_string(j + 1);
    Require(o.amplitude[j] > 0.0,
            "amplitude[" + jn + "] must be > 0 rad, got " + std::to_string(o.amplitude[j]));
    Require(o.max_speed[j] > 0.0,
            "max_speed[" + jn + "] must be > 0 rad/s, got " + std::to_string(o.max_speed[j]));
    // The run starts at rest at the centre, so the swing is capped by the nearer stop.
    const double lo = g.q_min(j) + o.limit_margin;
    const double hi = g.q_max(j) - o.limit_margin;
    amplitude[j] = std::min({o.amplitude[j], centre(j) - lo, hi - centre(j)});
    Require(amplitude[j] >= kMinAmplitude,
            jn + " starts at " + std::to_string(centre(j)) + " rad, leaving only " +
                std::to_string(amplitude[j]) + " rad to the nearer stop of [" + std::to_string(lo) +
                ", " + std::to_string(hi) +
                "] rad (stops minus margin); move the robot towards mid-range first");
    e.centre_[j] = centre(j);
    // Joint 1 on odd, joint 2 on even multiples of f0.
    for (int l = j + 1; l * o.base_frequency <= o.max_frequency + 1e-12; l += 2) {
      e.frequency_[j].push_back(l * o.base_frequency);
    }
    const double count = static_cast<double>(e.frequency_[j].size());
    for (std::size_t l = 0; l < e.frequency_[j].size(); ++l) {
      const double idx = static_cast<double>(l + 1);
      e.phase_[j].push_back(-kPi * idx * (idx - 1.0) / count);
    }
    const std::vector<double>& weight = o.harmonic_weight[static_cast<std::size_t>(robot)][j];
    if (weight.empty()) {
      e.weight_[j].assign(e.frequency_[j].size(), 1.0);
    } else {
      Require(weight.size() == e.frequency_[j].size(),
              "robot" + std::to_string(robot + 1) + " " + jn + ": " +
                  std::to_string(weight.size()) + " harmonic weights for " +
                  std::to_string(e.frequency_[j].size()) + " harmonics");
      double sum = 0.0;
      for (double c : weight) {
        Require(std::isfinite(c) && c >= 0.0,
                "robot" + std::to_string(robot + 1) + " " + jn +
                    ": harmonic weights must be finite and >= 0, got " + std::to_string(c));
        sum += c;
      }
      Require(sum > 0.0, "robot" + std::to_string(robot + 1) + " " + jn +
                             ": every harmonic weight is 0 (the joint would not move)");
      e.weight_[j] = weight;
    }
    e.scale_[j] = 1.0;
  }
  // Everything is linear in the scale: measure the unit-scale extremes on a 1 ms grid and
  // scale each joint to the tighter of its two limits.
  std::array<double, 2> max_dev{}, max_speed{};
  const int n = static_cast<int>(std::ceil(o.duration / 1e-3));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(o.duration, k * 1e-3);
    for (int j = 0; j < 2; ++j) {
      const JointReference r = e.Evaluate(j, t);
      max_dev[j] = std::max(max_dev[j], std::abs(r.q - centre(j)));
      max_speed[j] = std::max(max_speed[j], std::abs(r.qd));
    }
  }
  for (int j = 0; j < 2; ++j) {
    e.scale_[j] = std::min(amplitude[j] / max_dev[j], o.max_speed[j] / max_speed[j]);
  }
  return e;
}

}  // namespace fhc::ident
