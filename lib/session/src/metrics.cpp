#include "fhc/session/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace fhc::session {

void MetricsAccumulator::Add(const TickRecord& r) noexcept {
  ++m_.samples;
  for (std::size_t i = 0; i < 2; ++i) {
    for (std::size_t a = 0; a < 2; ++a) {
      const double e = r.robot[i].x[a] - r.robot[i].xd[a];
      sum_sq_[i][a] += e * e;
      m_.max_e[i][a] = std::max(m_.max_e[i][a], std::abs(e));
    }
  }
  bool out = false;
  bool on = false;
  for (std::size_t a = 0; a < 2; ++a) {
    const double e_a = std::abs(r.coord.e_a[a]);
    m_.max_e_a_axis[a] = std::max(m_.max_e_a_axis[a], e_a);
    m_.max_e_a = std::max(m_.max_e_a, e_a);
    out |= e_a > epsilon_;
    const bool now = r.coord.engaged[a] != 0;
    on |= now;
    engaged_axis_[a] += now ? 1 : 0;
    m_.switches += (now && !previous_[a]) ? 1 : 0;
    previous_[a] = now;
    sum_r_sq_ += r.coord.r1[a] * r.coord.r1[a] + r.coord.r2[a] * r.coord.r2[a];
  }
  m_.max_e_a_norm = std::max(m_.max_e_a_norm, std::hypot(r.coord.e_a[0], r.coord.e_a[1]));
  outside_ += out ? 1 : 0;
  engaged_ += on ? 1 : 0;
}

RunMetrics MetricsAccumulator::Result() const noexcept {
  RunMetrics m = m_;
  if (m.samples == 0) return m;
  const double n = static_cast<double>(m.samples);
  for (std::size_t i = 0; i < 2; ++i) {
    for (std::size_t a = 0; a < 2; ++a) m.rms_e[i][a] = std::sqrt(sum_sq_[i][a] / n);
  }
  for (std::size_t a = 0; a < 2; ++a) {
    m.engaged_frac_axis[a] = static_cast<double>(engaged_axis_[a]) / n;
  }
  m.frac_outside = static_cast<double>(outside_) / n;
  m.engaged_frac = static_cast<double>(engaged_) / n;
  m.rms_r = std::sqrt(sum_r_sq_ / n);
  return m;
}

RunMetrics ComputeMetrics(std::span<const TickRecord> records, double epsilon) {
  MetricsAccumulator acc(epsilon);
  for (const TickRecord& r : records) acc.Add(r);
  return acc.Result();
}

void AddMetricsToSummary(const RunMetrics& m, std::map<std::string, double>& s) {
  const char* axis[2] = {"x", "y"};
  s["samples"] = static_cast<double>(m.samples);
  for (int i = 0; i < 2; ++i) {
    for (int a = 0; a < 2; ++a) {
      const std::string tag = "e" + std::to_string(i + 1) + "_" + axis[a] + "_m";
      s["rms_" + tag] = m.rms_e[i][a];
      s["max_abs_" + tag] = m.max_e[i][a];
    }
  }
  for (int a = 0; a < 2; ++a) {
    s[std::string("max_abs_e_a_") + axis[a] + "_m"] = m.max_e_a_axis[a];
    s[std::string("engaged_frac_") + axis[a]] = m.engaged_frac_axis[a];
  }
  s["max_abs_e_a_m"] = m.max_e_a;
  s["max_e_a_norm_m"] = m.max_e_a_norm;
  s["frac_outside"] = m.frac_outside;
  s["engaged_frac"] = m.engaged_frac;
  s["switches"] = static_cast<double>(m.switches);
  s["rms_r_m"] = m.rms_r;
}

}  // namespace fhc::session
