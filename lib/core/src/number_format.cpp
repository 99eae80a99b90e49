#include "fhc/core/number_format.h"

#include <cmath>

namespace fhc {

std::string FormatYamlNumber(double value) {
  if (std::isnan(value)) return ".nan";
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  char buffer[kMaxNumberChars];
  char* end = AppendShortest(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, end);
}

}  // namespace fhc
