// Colours of the figure renderer and the default colour-blind-safe palette.
//
// The series palette is Okabe & Ito's (2008) eight colours, which stay distinguishable under
// protanopia, deuteranopia and tritanopia and in greyscale print by lightness; yellow is
// last because it has too little contrast on white to carry a thin line.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace fhc::plot {

/// sRGB colour with opacity (alpha in [0, 1]; 1 = opaque).
struct Color {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  double alpha = 1.0;

  /// From 0xRRGGBB.
  static constexpr Color Hex(std::uint32_t rgb, double alpha = 1.0) {
    return Color{static_cast<std::uint8_t>((rgb >> 16) & 0xFF),
                 static_cast<std::uint8_t>((rgb >> 8) & 0xFF),
                 static_cast<std::uint8_t>(rgb & 0xFF), alpha};
  }
  /// The same colour with another opacity.
  constexpr Color WithAlpha(double a) const { return Color{r, g, b, a}; }
  /// "#rrggbb" (opacity is not part of it; SVG carries it as a separate attribute).
  std::string HexString() const;

  friend constexpr bool operator==(const Color&, const Color&) = default;
};

namespace palette {
inline constexpr Color kBlack = Color::Hex(0x000000);
inline constexpr Color kOrange = Color::Hex(0xE69F00);
inline constexpr Color kSkyBlue = Color::Hex(0x56B4E9);
inline constexpr Color kBluishGreen = Color::Hex(0x009E73);
inline constexpr Color kYellow = Color::Hex(0xF0E442);
inline constexpr Color kBlue = Color::Hex(0x0072B2);
inline constexpr Color kVermillion = Color::Hex(0xD55E00);
inline constexpr Color kReddishPurple = Color::Hex(0xCC79A7);

inline constexpr Color kWhite = Color::Hex(0xFFFFFF);
inline constexpr Color kAxis = Color::Hex(0x262626);
inline constexpr Color kGrid = Color::Hex(0xE3E3E3);
inline constexpr Color kMutedText = Color::Hex(0x6E6E6E);

/// Default fill of a horizontal band (the ±ε tolerance band).
inline constexpr Color kBand = kSkyBlue.WithAlpha(0.28);
/// Default fill of a shaded x-span (coordinator engaged).
inline constexpr Color kSpan = kOrange.WithAlpha(0.22);
/// Default colour of a vertical marker (the load-change instant).
inline constexpr Color kMarker = kBlack;

/// Series colour i of the default cycle (wraps after eight).
Color SeriesColor(std::size_t i);
}  // namespace palette

}  // namespace fhc::plot
