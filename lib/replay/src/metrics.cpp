#include "fhc/replay/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace fhc::replay {

RunMetrics ComputeMetrics(std::span<const session::TickRecord> records, double epsilon) {
  RunMetrics m;
  m.samples = static_cast<long>(records.size());
  if (records.empty()) return m;
  double sum_sq[2][2] = {};
  double sum_r_sq = 0;
  long outside = 0;
  long engaged = 0;
  bool previous[2] = {false, false};
  for (const session::TickRecord& r : records) {
    for (std::size_t i = 0; i < 2; ++i) {
      for (std::size_t a = 0; a < 2; ++a) {
        const double e = r.robot[i].x[a] - r.robot[i].xd[a];
        sum_sq[i][a] += e * e;
        m.max_e[i][a] = std::max(m.max_e[i][a], std::abs(e));
      }
    }
    bool out = false;
    bool on = false;
    for (std::size_t a = 0; a < 2; ++a) {
      const double e_a = std::abs(r.coord.e_a[a]);
      m.max_e_a = std::max(m.max_e_a, e_a);
      out |= e_a > epsilon;
      const bool now = r.coord.engaged[a] != 0;
      on |= now;
      m.switches += (now && !previous[a]) ? 1 : 0;
      previous[a] = now;
      sum_r_sq += r.coord.r1[a] * r.coord.r1[a] + r.coord.r2[a] * r.coord.r2[a];
    }
    outside += out ? 1 : 0;
    engaged += on ? 1 : 0;
  }
  const double n = static_cast<double>(records.size());
  for (std::size_t i = 0; i < 2; ++i) {
    for (std::size_t a = 0; a < 2; ++a) m.rms_e[i][a] = std::sqrt(sum_sq[i][a] / n);
  }
  m.frac_outside = static_cast<double>(outside) / n;
  m.engaged_frac = static_cast<double>(engaged) / n;
  m.rms_r = std::sqrt(sum_r_sq / n);
  return m;
}

}  // namespace fhc::replay
