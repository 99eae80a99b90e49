// Shape parameters, bounds and the shipped tune config.
#include "fhc/tune/shape.h"

#include <gtest/gtest.h>

#include "fhc/config/binder.h"
#include "fhc/core/paths.h"
#include "fhc/core/status.h"
#include "fhc/tune/objective.h"

namespace fhc::tune {
namespace {

ExitCode CodeOf(const std::function<void()>& f, std::string* message = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (message) *message = e.what();
    return e.code();
  }
  return ExitCode::kOk;
}

TEST(ShapeParams, GetSetRoundTripEveryParameterAndLeaveEpsilon) {
  coord::CoordinatorParams<double> p;
  for (int k = 0; k < kNumShapeParams; ++k) SetShape(p, k, 1e-3 * (k + 1));
  for (int k = 0; k < kNumShapeParams; ++k) EXPECT_EQ(GetShape(p, k), 1e-3 * (k + 1));
  EXPECT_EQ(p.epsilon, coord::CoordinatorParams<double>{}.epsilon);
  EXPECT_EQ(p.r_max, 5e-3);  // index order = kShapeParamNames order
  EXPECT_EQ(ShapeParamIndex("output_width"), 5);
}

TEST(ShapeParams, FreeAndFixLists) {
  FreeMask m = ParseFreeMask({"r_max,band_slope"}, {});
  EXPECT_EQ(m, (FreeMask{false, false, false, true, true, false}));
  m = ParseFreeMask({}, {"release_ratio", "zero_band"});
  EXPECT_EQ(m, (FreeMask{false, false, true, true, true, true}));
  m = ParseFreeMask({"r_max,band_slope"}, {"band_slope"});
  EXPECT_EQ(m, (FreeMask{false, false, false, false, true, false}));
  std::string msg;
  EXPECT_EQ(CodeOf([] { ParseFreeMask({"epsilon"}, {}); }, &msg), ExitCode::kUsage);
  EXPECT_NE(msg.find("never tuned"), std::string::npos) << msg;
  EXPECT_EQ(CodeOf([] { ParseFreeMask({"rmax"}, {}); }, &msg), ExitCode::kUsage);
  EXPECT_NE(msg.find("r_max"), std::string::npos) << msg;  // lists the valid names
  EXPECT_EQ(CodeOf([] { ParseFreeMask({"r_max"}, {"r_max"}); }), ExitCode::kUsage);
}

TEST(ShapeBounds, DefaultBoxHoldsThePaperShape) {
  EXPECT_EQ(CodeOf([] { ValidateBounds(ShapeBounds{}, coord::CoordinatorParams<double>{}, 0.03); }),
            ExitCode::kOk);
}

TEST(ShapeBounds, InfeasibleBoxesAreRefusedNamingTheParameter) {
  const coord::CoordinatorParams<double> p;
  struct Case {
    int k;
    std::array<double, 2> range;
    const char* expect;
  };
  const Case cases[] = {
      {4, {2.0, 1.0}, "bounds.r_max = [2, 1]"},     // empty box
      {1, {0.08, 0.48}, "below 0.5"},               // δ may reach ε/2
      {3, {0.02, 3.0}, "lower − fd_step"},          // stencil would reach w <= 0
      {0, {0.1, 0.99}, "<= 1"},                     // stencil would reach h > 1
      {5, {1.5, 3.0}, "start value output_width"},  // W = ε lies outside [1.5ε, 3ε]
  };
  for (const Case& c : cases) {
    ShapeBounds b;
    b.range[static_cast<std::size_t>(c.k)] = c.range;
    std::string msg;
    EXPECT_EQ(CodeOf([&] { ValidateBounds(b, p, 0.03); }, &msg), ExitCode::kConfig) << c.expect;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
  }
}

TEST(TuneConfig, ShippedFileIsExactlyTheDefaults) {
  // configs/tune.yaml documents every value; it must say what the code does without it.
  config::ConfigDocument doc;
  doc.AddFile(DataRoot() / "configs/tune.yaml");
  TuneSettings read;
  config::ReadConfig(doc, read);
  EXPECT_EQ(config::FirstDifference(config::WriteConfig(read), config::WriteConfig(TuneSettings{})),
            "");
}

}  // namespace
}  // namespace fhc::tune
