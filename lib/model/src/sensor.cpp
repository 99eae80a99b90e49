#include "fhc/model/sensor.h"

#include <cmath>
#include <string>

#include "fhc/core/status.h"

namespace fhc::model {

void ValidateSensor(const PotentiometerAdc& adc, const char* name) {
  const std::string where = std::string(name);
  if (adc.bits < 1 || adc.bits > 24) {
    throw Error(ExitCode::kConfig,
                where + ".bits must be in 1..24, got " + std::to_string(adc.bits));
  }
  if (!(adc.angle_high > adc.angle_low) || !std::isfinite(adc.angle_low) ||
      !std::isfinite(adc.angle_high)) {
    throw Error(ExitCode::kConfig, where + ": angle_high (" + std::to_string(adc.angle_high) +
                                       ") must exceed angle_low (" + std::to_string(adc.angle_low) +
                                       ")");
  }
  if (!(adc.noise_counts >= 0.0)) {
    throw Error(ExitCode::kConfig,
                where + ".noise_counts must be >= 0, got " + std::to_string(adc.noise_counts));
  }
}

std::int32_t AngleToCounts(const PotentiometerAdc& adc, double q, double noise) noexcept {
  const double full_scale = adc.FullScale();
  const double ideal = (q - adc.angle_low) / (adc.angle_high - adc.angle_low) * full_scale;
  const double reading = std::nearbyint(ideal + noise);
  // The negated comparison maps a NaN angle to the low rail instead of undefined casts.
  if (!(reading > 0.0)) return 0;
  if (reading > full_scale) return adc.FullScale();
  return static_cast<std::int32_t>(reading);
}

AdcCalibration NominalCalibration(const PotentiometerAdc& adc) noexcept {
  return {adc.Lsb(), adc.angle_low};
}

}  // namespace fhc::model
