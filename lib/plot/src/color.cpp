#include "fhc/plot/color.h"

#include <array>
#include <cstdio>

namespace fhc::plot {

std::string Color::HexString() const {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g, b);
  return buf;
}

namespace palette {
Color SeriesColor(std::size_t i) {
  static constexpr std::array<Color, 8> kCycle = {
      kBlue, kVermillion, kBluishGreen, kOrange, kReddishPurple, kSkyBlue, kBlack, kYellow};
  return kCycle[i % kCycle.size()];
}
}  // namespace palette

}  // namespace fhc::plot
