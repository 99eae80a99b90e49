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

}  // namespace fhc::coord
