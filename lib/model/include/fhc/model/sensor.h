// Joint-angle sensing: a potentiometer on each joint read by the DAQ's ADC (paper §5).
// The potentiometer maps the joint angle linearly onto the ADC input span, so the true
// chain is
//   counts = clamp(round((q − q_lo)/(q_hi − q_lo)·(2^bits − 1) + n), 0, 2^bits − 1),
//   n ~ N(0, σ²) [counts]  (wiper and ADC noise)
// and the software turns counts back into angles with a calibration q = gain·counts +
// offset, which a lab determines by moving the joint to known angles. The nominal
// calibration inverts the true chain exactly, so quantisation leaves at most ½ LSB.
#pragma once

#include <cstdint>

namespace fhc::model {

struct PotentiometerAdc {
  int bits = 14;              ///< ADC resolution (DAQ-2501: 14-bit inputs)
  double angle_low = -2.8;    ///< [rad] joint angle read as 0 counts
  double angle_high = 2.8;    ///< [rad] joint angle read as full scale (2^bits − 1)
  double noise_counts = 0.5;  ///< σ [counts] of additive Gaussian noise before rounding

  std::int32_t FullScale() const noexcept { return (std::int32_t{1} << bits) - 1; }
  /// Angle per count [rad].
  double Lsb() const noexcept { return (angle_high - angle_low) / FullScale(); }
};

/// counts → rad: q = gain·counts + offset.
struct AdcCalibration {
  double gain = 1.0;    ///< [rad/count]
  double offset = 0.0;  ///< [rad]
};

/// Throws fhc::Error(kConfig) naming `name` and the bad field (bits outside 1..24, an empty
/// or reversed span, negative noise).
void ValidateSensor(const PotentiometerAdc& adc, const char* name);

/// Counts for joint angle q [rad] with a noise sample `noise` [counts] (0 for an ideal
/// read); saturates at the rails like a real ADC. Real-time safe.
std::int32_t AngleToCounts(const PotentiometerAdc& adc, double q, double noise) noexcept;

/// The calibration that inverts the sensor's nominal chain.
AdcCalibration NominalCalibration(const PotentiometerAdc& adc) noexcept;

inline double CountsToAngle(const AdcCalibration& cal, std::int32_t counts) noexcept {
  return cal.gain * static_cast<double>(counts) + cal.offset;
}

}  // namespace fhc::model
