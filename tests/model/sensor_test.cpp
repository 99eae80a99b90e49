// Potentiometer + ADC: quantisation and calibration round trip, rails, validation.
#include "fhc/model/sensor.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fhc/core/status.h"

namespace fhc::model {
namespace {

TEST(Sensor, RoundTripIsWithinHalfAnLsb) {
  for (int bits : {10, 12, 14, 16}) {
    PotentiometerAdc adc;
    adc.bits = bits;
    adc.angle_low = -2.5;
    adc.angle_high = 2.9;
    const AdcCalibration cal = NominalCalibration(adc);
    const double half_lsb = 0.5 * adc.Lsb();
    double worst = 0.0;
    for (double q = adc.angle_low; q <= adc.angle_high; q += 1.3e-4) {
      const double back = CountsToAngle(cal, AngleToCounts(adc, q, 0.0));
      worst = std::max(worst, std::abs(back - q));
    }
    // ½ LSB plus a few ulps of the affine map (1e-15 rad).
    EXPECT_LE(worst, half_lsb + 1e-15) << bits << " bits";
    // and the bound is tight: quantisation does reach almost ½ LSB.
    EXPECT_GT(worst, 0.9 * half_lsb) << bits << " bits";
  }
}

TEST(Sensor, FourteenBitDefaultsAndRails) {
  PotentiometerAdc adc;
  EXPECT_EQ(adc.FullScale(), 16383);
  EXPECT_EQ(AngleToCounts(adc, adc.angle_low, 0.0), 0);
  EXPECT_EQ(AngleToCounts(adc, adc.angle_high, 0.0), 16383);
  EXPECT_EQ(AngleToCounts(adc, 10.0, 0.0), 16383);
  EXPECT_EQ(AngleToCounts(adc, -10.0, 0.0), 0);
  EXPECT_EQ(AngleToCounts(adc, std::nan(""), 0.0), 0);
  // Noise is added in counts before rounding.
  // (q = 0 would sit exactly on a rounding tie, 8191.5 counts.)
  const std::int32_t mid = AngleToCounts(adc, 0.01, 0.0);
  EXPECT_EQ(AngleToCounts(adc, 0.01, 3.0), mid + 3);
}

TEST(Sensor, ValidationNamesTheField) {
  PotentiometerAdc adc;
  adc.bits = 0;
  try {
    ValidateSensor(adc, "robot1.joint2.sensor");
    FAIL() << "bits = 0 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("robot1.joint2.sensor.bits"), std::string::npos);
  }
  adc = PotentiometerAdc{};
  adc.angle_high = adc.angle_low;
  EXPECT_THROW(ValidateSensor(adc, "s"), Error);
  adc = PotentiometerAdc{};
  adc.noise_counts = -1;
  EXPECT_THROW(ValidateSensor(adc, "s"), Error);
}

}  // namespace
}  // namespace fhc::model
