#include "fhc/plot/builders.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fhc/core/status.h"
#include "fhc/plot/render.h"

namespace fhc::plot {
namespace {

using ::testing::HasSubstr;

TEST(EngagementSpans, FollowTheSwitchWithZeroOrderHold) {
  const std::vector<double> t = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  const std::vector<double> on = {0, 0, 1, 1, 0, 1, 1};
  const auto spans = EngagementSpans(t, on, "engaged");
  ASSERT_EQ(spans.size(), 2u);
  EXPECT_DOUBLE_EQ(spans[0].x_begin, 0.2);
  EXPECT_DOUBLE_EQ(spans[0].x_end, 0.4);  // held until the sample that disengaged
  EXPECT_DOUBLE_EQ(spans[1].x_begin, 0.5);
  EXPECT_DOUBLE_EQ(spans[1].x_end, 0.6);  // still engaged at the end of the run
  EXPECT_TRUE(EngagementSpans(t, std::vector<double>(7, 0.0), "engaged").empty());
  EXPECT_THROW(EngagementSpans(t, std::vector<double>(3, 1.0), "engaged"), Error);
}

TEST(TrackingErrorFigure, ShowsMillimetresAgainstSecondsWithTheLoadChange) {
  const std::vector<double> t = {0.0, 1.0, 2.0};
  const std::vector<double> e = {0.001, -0.002, 0.0005};
  const std::vector<double> load = {1.5};
  const Figure f = TrackingErrorFigure({t, e, "without coordination"}, "Robot 1 X",
                                       "X tracking error e_1,x", load);
  ASSERT_EQ(f.panels.size(), 1u);
  const Panel& p = f.panels[0];
  EXPECT_EQ(p.x.unit, "s");
  EXPECT_EQ(p.y.unit, "mm");
  EXPECT_DOUBLE_EQ(p.series[0].y[1], -2.0);
  ASSERT_EQ(p.markers.size(), 1u);
  EXPECT_DOUBLE_EQ(p.markers[0].x, 1.5);
  EXPECT_EQ(p.markers[0].label, kLoadChangeLabel);
}

TEST(ConnectionErrorFigure, BandIsPlusMinusEpsilonInMillimetres) {
  const std::vector<double> t = {0.0, 1.0}, ex = {0.001, 0.004}, ey = {0.0, -0.001};
  const Figure f = ConnectionErrorFigure(t, ex, ey, 0.003, {}, "e_A");
  ASSERT_EQ(f.panels.size(), 2u);
  for (const Panel& p : f.panels) {
    ASSERT_EQ(p.bands.size(), 1u);
    EXPECT_DOUBLE_EQ(p.bands[0].y_low, -3.0);
    EXPECT_DOUBLE_EQ(p.bands[0].y_high, 3.0);
    EXPECT_THAT(p.bands[0].label, HasSubstr("3 mm"));
  }
  EXPECT_THROW(ConnectionErrorFigure(t, ex, ey, -0.001, {}, ""), Error);
  const std::vector<double> short_y = {0.0};
  try {
    ConnectionErrorFigure(t, ex, short_y, 0.003, {}, "");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    EXPECT_THAT(e.what(), HasSubstr("1 samples but its time vector has 2"));
  }
}

TEST(CompensationFigure, ShadesEngagementPerAxis) {
  const std::vector<double> t = {0, 1, 2, 3}, r1 = {0, -0.001, 0, 0}, r2 = {0, 0, 0.001, 0};
  const std::vector<double> ex = {0, 1, 1, 0}, ey = {0, 0, 0, 0};
  const Figure f =
      CompensationFigure(t, {{"x", r1, r2, ex}, {"y", r2, r1, ey}}, std::vector<double>{2.0}, "R");
  ASSERT_EQ(f.panels.size(), 2u);
  ASSERT_EQ(f.panels[0].spans.size(), 1u);
  EXPECT_DOUBLE_EQ(f.panels[0].spans[0].x_begin, 1.0);
  EXPECT_DOUBLE_EQ(f.panels[0].spans[0].x_end, 3.0);
  EXPECT_TRUE(f.panels[1].spans.empty());
  EXPECT_EQ(f.panels[0].series.size(), 2u);
  EXPECT_DOUBLE_EQ(f.panels[0].series[0].y[1], -1.0);
}

TEST(SweepFigure, GroupsMetricsByQuantityAndUnit) {
  const std::vector<double> eps = {0.001, 0.002, 0.003};
  const Figure f = SweepFigure(eps,
                               {{"RMS e_1,x", "tracking error", "mm", 1e3, {0.001, 0.0012, 0.0015}},
                                {"max |e_A|", "tracking error", "mm", 1e3, {0.004, 0.005, 0.006}},
                                {"engaged", "engaged fraction", "%", 100.0, {0.3, 0.2, 0.1}}},
                               "sweep");
  ASSERT_EQ(f.panels.size(), 2u);
  EXPECT_EQ(f.panels[0].series.size(), 2u);
  EXPECT_DOUBLE_EQ(f.panels[0].series[0].x[2], 3.0);
  EXPECT_DOUBLE_EQ(f.panels[1].series[0].y[0], 30.0);
  EXPECT_TRUE(f.panels[0].series[0].point_markers);
}

TEST(MembershipFigure, OnePanelPerVariableWithUnitMuAxis) {
  MembershipPanel mp;
  mp.title = "e_A, disengaged";
  mp.variable = "connection error e_A";
  mp.universe = {-0.006, -0.003, 0.0, 0.003, 0.006};
  mp.curves = {{"N", {1, 1, 0, 0, 0}}, {"Z", {0, 1, 1, 1, 0}}, {"P", {0, 0, 0, 1, 1}}};
  mp.marks = {-0.003, 0.003};
  mp.mark_labels = {"\u2212\u03b5", "+\u03b5"};
  const Figure f = MembershipFigure({mp, mp}, "Fig. 5", 2);
  ASSERT_EQ(f.panels.size(), 2u);
  EXPECT_EQ(f.cols, 2);
  EXPECT_DOUBLE_EQ(f.panels[0].series[0].x[0], -6.0);
  EXPECT_EQ(f.panels[0].markers.size(), 2u);
  // It renders: three terms per panel reach the SVG as series.
  const RenderedFigure r = RenderFigure(f, RenderOptions{}, false, true);
  EXPECT_EQ(r.layout.SeriesStrokeCount(), 6);
  mp.curves[0].degree.pop_back();
  EXPECT_THROW(MembershipFigure({mp}, "", 1), Error);
}

TEST(MeasuredVsSimulatedFigure, ShowsDegrees) {
  const std::vector<double> t = {0, 1}, q = {0.0, M_PI / 2}, qs = {0.0, M_PI / 4};
  const Figure f = MeasuredVsSimulatedFigure(t, {{"robot 1, joint 1", q, qs}}, "fit");
  ASSERT_EQ(f.panels.size(), 1u);
  EXPECT_NEAR(f.panels[0].series[0].y[1], 90.0, 1e-12);
  EXPECT_NEAR(f.panels[0].series[1].y[1], 45.0, 1e-12);
  EXPECT_EQ(f.panels[0].y.unit, "\u00b0");
}

}  // namespace
}  // namespace fhc::plot
