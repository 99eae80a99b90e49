#include "fhc/coord/params.h"

#include <cmath>

#include "fhc/core/number_format.h"
#include "fhc/core/units.h"

namespace fhc::coord {

void CheckEpsilon(double epsilon, const std::string& what, ExitCode code) {
  if (std::isfinite(epsilon) && epsilon >= kMinEpsilon && epsilon <= kMaxEpsilon) return;
  throw Error(code, what + ": the tolerance ε = " + FormatYamlNumber(MToMm(epsilon)) +
                        " mm is outside [" + FormatYamlNumber(MToMm(kMinEpsilon)) + ", " +
                        FormatYamlNumber(MToMm(kMaxEpsilon)) + "] mm");
}

double ParseEpsilon(std::string_view text, std::string_view option) {
  return ParseQuantityOption(text, option, kEpsilonQuantity);
}

}  // namespace fhc::coord
