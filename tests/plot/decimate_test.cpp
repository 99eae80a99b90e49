#include "fhc/plot/decimate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <vector>

namespace fhc::plot {
namespace {

// A 20 s run at 1 kHz like a session: a slow sine, a fast ripple and two one-sample spikes
// whose values are the global extremes.
struct Signal {
  std::vector<double> t, y;
  std::size_t i_max = 0, i_min = 0;
};

Signal MakeSignal() {
  Signal s;
  const std::size_t n = 20000;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 1e-3 * static_cast<double>(i);
    s.t.push_back(t);
    s.y.push_back(std::sin(0.7 * t) + 0.2 * std::sin(157.0 * t));
  }
  s.i_max = 12345;
  s.i_min = 4321;
  s.y[s.i_max] = 3.0;
  s.y[s.i_min] = -2.5;
  return s;
}

const AxisMap kMapX{0.0, 20.0, 100.0, 1100.0};  // 1000 px wide
const AxisMap kMapY{-3.0, 3.0, 700.0, 100.0};   // 600 px tall, y grows down

bool HasVertex(const Pieces& pieces, Point p) {
  for (const auto& piece : pieces) {
    for (const Point& v : piece) {
      if (v.x == p.x && v.y == p.y) return true;
    }
  }
  return false;
}

TEST(DecimateMinMax, GlobalExtremesLandOnTheirExactPixels) {
  const Signal s = MakeSignal();
  const Pieces pieces = DecimateMinMax(s.t, s.y, kMapX, kMapY, false);
  ASSERT_EQ(pieces.size(), 1u);
  // Four vertices per column at most (first, min, max, last): 20 000 samples over 1000
  // columns shrink to ≤ 4 004 vertices.
  EXPECT_LE(VertexCount(pieces), 4u * 1001u);
  EXPECT_GT(VertexCount(pieces), 1000u);
  for (std::size_t k : {s.i_max, s.i_min}) {
    const Point exact{kMapX.ToPixel(s.t[k]), kMapY.ToPixel(s.y[k])};
    EXPECT_TRUE(HasVertex(pieces, exact)) << "sample " << k;
  }
}

// Oracle by brute force: for every pixel column, the vertical extent of the decimated line
// in that column equals the extent of all raw samples in it (nothing clipped, nothing
// invented), and the vertices keep the samples' order (x never goes backwards).
TEST(DecimateMinMax, EveryColumnKeepsItsRawExtent) {
  const Signal s = MakeSignal();
  const Pieces pieces = DecimateMinMax(s.t, s.y, kMapX, kMapY, false);
  std::map<long, std::pair<double, double>> raw, kept;
  auto grow = [](std::map<long, std::pair<double, double>>& m, Point p) {
    const long c = static_cast<long>(std::floor(p.x));
    auto [it, inserted] = m.try_emplace(c, p.y, p.y);
    if (!inserted) {
      it->second.first = std::min(it->second.first, p.y);
      it->second.second = std::max(it->second.second, p.y);
    }
  };
  for (std::size_t i = 0; i < s.t.size(); ++i)
    grow(raw, {kMapX.ToPixel(s.t[i]), kMapY.ToPixel(s.y[i])});
  double previous_x = -1.0;
  for (const Point& v : pieces[0]) {
    grow(kept, v);
    EXPECT_GE(v.x, previous_x);
    previous_x = v.x;
  }
  ASSERT_EQ(raw.size(), kept.size());
  for (const auto& [column, extent] : raw) {
    ASSERT_TRUE(kept.count(column)) << column;
    EXPECT_EQ(kept[column].first, extent.first) << column;
    EXPECT_EQ(kept[column].second, extent.second) << column;
  }
}

TEST(DecimateMinMax, NonFiniteSamplesBreakTheLine) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> x = {0, 1, 2, 3, 4, 5, 6, 7};
  const std::vector<double> y = {0, 1, nan, 1, 2, std::numeric_limits<double>::infinity(), 1, 0};
  const Pieces p = DecimateMinMax(x, y, AxisMap{0, 7, 0, 700}, AxisMap{0, 2, 200, 0}, false);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].size(), 2u);
  EXPECT_EQ(p[1].size(), 2u);
  EXPECT_EQ(p[2].size(), 2u);
}

TEST(DecimateMinMax, EmptyAndNanOnlySeriesGiveNoPieces) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(DecimateMinMax({}, {}, kMapX, kMapY, false).empty());
  const std::vector<double> x = {0, 1, 2}, y = {nan, nan, nan};
  EXPECT_TRUE(DecimateMinMax(x, y, kMapX, kMapY, false).empty());
}

// Zero-order hold: each value is held until the next sample's time, so a step series
// from (0,0),(1,1),(2,0) visits (1,0) and (2,1) as corners.
TEST(DecimateMinMax, StepSeriesHoldsValuesUntilTheNextSample) {
  const std::vector<double> x = {0, 1, 2}, y = {0, 1, 0};
  const AxisMap mx{0, 2, 0, 200}, my{0, 1, 100, 0};
  const Pieces p = DecimateMinMax(x, y, mx, my, true);
  ASSERT_EQ(p.size(), 1u);
  ASSERT_EQ(p[0].size(), 5u);
  EXPECT_DOUBLE_EQ(p[0][1].x, 100.0);
  EXPECT_DOUBLE_EQ(p[0][1].y, 100.0);  // (1, 0)
  EXPECT_DOUBLE_EQ(p[0][3].x, 200.0);
  EXPECT_DOUBLE_EQ(p[0][3].y, 0.0);  // (2, 1)
}

TEST(ClipPieces, CutsSegmentsAtTheRectangleAndSplitsReentries) {
  const Rect r{0, 0, 100, 100};
  // In, out through the right edge at y = 50, back in through the same edge at y = 80.
  const Pieces in = {{{50, 50}, {150, 50}, {150, 80}, {50, 80}}};
  const Pieces out = ClipPieces(in, r);
  ASSERT_EQ(out.size(), 2u);
  ASSERT_EQ(out[0].size(), 2u);
  EXPECT_DOUBLE_EQ(out[0][1].x, 100.0);
  EXPECT_DOUBLE_EQ(out[0][1].y, 50.0);
  EXPECT_DOUBLE_EQ(out[1][0].x, 100.0);
  EXPECT_DOUBLE_EQ(out[1][0].y, 80.0);
  // A segment entirely outside disappears; an isolated vertex inside stays.
  EXPECT_TRUE(ClipPieces({{{-10, -10}, {-5, 200}}}, r).empty());
  EXPECT_EQ(ClipPieces({{{5, 5}}}, r).size(), 1u);
}

TEST(LengthInside, MeasuresTheClippedLength) {
  // A 3-4-5 diagonal from (0,0) to (30,40) crossing a 15×100 rectangle at x ∈ [0, 15]:
  // half its length, 25 px, lies inside.
  const Pieces p = {{{0, 0}, {30, 40}}};
  EXPECT_NEAR(LengthInside(p, Rect{0, 0, 15, 100}), 25.0, 1e-12);
  EXPECT_DOUBLE_EQ(LengthInside(p, Rect{40, 0, 10, 10}), 0.0);
}

}  // namespace
}  // namespace fhc::plot
