// The run metrics (one implementation for capture's session.yaml summary and fhc-replay's
// summary.csv), checked on records whose statistics are known in closed form.
#include "fhc/session/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace fhc::session {
namespace {

// n ticks: robot 1's x error alternates ±c (RMS c, max c), robot 2's y error is a constant
// −d; e_A = (3, −4)·u on tick 0 only (|e_A| = 5u), 0 elsewhere; the x switch is on for ticks
// [2, 5) and [7, 8), the y switch for [4, 6); R1x = r whenever the x switch is on.
std::vector<TickRecord> Known(int n, double c, double d, double u, double r) {
  std::vector<TickRecord> records(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    TickRecord& t = records[static_cast<std::size_t>(k)];
    t.robot[0].xd = {0.3, 0.1};
    t.robot[0].x = {0.3 + (k % 2 == 0 ? c : -c), 0.1};
    t.robot[1].xd = {0.05, 0.2};
    t.robot[1].x = {0.05, 0.2 - d};
    if (k == 0) t.coord.e_a = {3 * u, -4 * u};
    const bool x_on = (k >= 2 && k < 5) || k == 7;
    const bool y_on = k >= 4 && k < 6;
    t.coord.engaged = {x_on ? 1 : 0, y_on ? 1 : 0};
    t.coord.r1 = {x_on ? r : 0.0, 0.0};
  }
  return records;
}

TEST(RunMetrics, KnownRecordsGiveTheirClosedFormStatistics) {
  const double c = 2e-3, d = 1e-3, u = 1e-3, r = 4e-3;
  const std::vector<TickRecord> records = Known(10, c, d, u, r);
  const RunMetrics m = ComputeMetrics(records, /*epsilon=*/3.5e-3);
  EXPECT_EQ(m.samples, 10);
  EXPECT_NEAR(m.rms_e[0][0], c, 1e-15);
  EXPECT_NEAR(m.max_e[0][0], c, 1e-15);
  EXPECT_NEAR(m.rms_e[1][1], d, 1e-15);
  EXPECT_EQ(m.rms_e[0][1], 0.0);
  EXPECT_EQ(m.max_e_a_axis[0], 3 * u);
  EXPECT_EQ(m.max_e_a_axis[1], 4 * u);
  EXPECT_EQ(m.max_e_a, 4 * u);
  EXPECT_NEAR(m.max_e_a_norm, 5 * u, 1e-15);
  EXPECT_EQ(m.frac_outside, 0.1);  // |e_A,y| = 4 mm > 3.5 mm on one tick of ten
  EXPECT_EQ(m.engaged_frac_axis[0], 0.4);
  EXPECT_EQ(m.engaged_frac_axis[1], 0.2);
  EXPECT_EQ(m.engaged_frac, 0.5);  // ticks 2, 3, 4, 5, 7
  EXPECT_EQ(m.switches, 3);        // x on at 2 and 7, y on at 4
  EXPECT_NEAR(m.rms_r, r * std::sqrt(0.4), 1e-15);
  // The tolerance is strict: |e_A| = ε is inside.
  EXPECT_EQ(ComputeMetrics(records, 4 * u).frac_outside, 0.0);
}

TEST(RunMetrics, AccumulatorTickByTickEqualsTheWholeRunAndEmptyIsZero) {
  const std::vector<TickRecord> records = Known(9, 1e-3, 2e-3, 1e-3, 1e-3);
  MetricsAccumulator acc(3e-3);
  for (const TickRecord& t : records) acc.Add(t);
  std::map<std::string, double> a, b;
  AddMetricsToSummary(acc.Result(), a);
  AddMetricsToSummary(ComputeMetrics(records, 3e-3), b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.size(), 19u);
  for (const char* key : {"samples", "rms_e1_x_m", "max_abs_e2_y_m", "max_abs_e_a_x_m",
                          "max_abs_e_a_m", "max_e_a_norm_m", "frac_outside", "engaged_frac_x",
                          "engaged_frac", "switches", "rms_r_m"}) {
    EXPECT_EQ(a.count(key), 1u) << key;
  }
  std::map<std::string, double> empty;
  AddMetricsToSummary(MetricsAccumulator(3e-3).Result(), empty);
  for (const auto& [key, value] : empty) EXPECT_EQ(value, 0.0) << key;
}

}  // namespace
}  // namespace fhc::session
