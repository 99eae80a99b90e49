// Text measurement and drawing for the PNG backend (and the layout, which measures with the
// same engine so the PNG's text fits exactly where the layout put it).
//
// FreeType (OpenCV's freetype module) with DejaVu Sans is the default. When the module is
// not built or the font cannot be loaded, the engine falls back to OpenCV's Hershey
// simplex font and says so in a warning for the caller: the library never prints.
// Hershey has ASCII only, so text is transliterated for it (U+2212 → "-", ε → "eps", ...).
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/plot/color.h"
#include "fhc/plot/decimate.h"

namespace cv {
class Mat;
}

namespace fhc::plot {

struct TextExtent {
  double width = 0.0;    ///< advance width, px
  double ascent = 0.0;   ///< baseline to top of digits and capitals, px
  double descent = 0.0;  ///< baseline to bottom of descenders, px
  double Height() const { return ascent + descent; }
};

class TextEngine {
 public:
  /// Loads `font_path` through FreeType unless `force_hershey`; on failure falls back to
  /// Hershey and appends the reason to *warnings.
  TextEngine(const std::string& font_path, bool force_hershey, std::vector<std::string>* warnings);
  ~TextEngine();
  TextEngine(const TextEngine&) = delete;
  TextEngine& operator=(const TextEngine&) = delete;

  bool UsesFreeType() const;
  /// Extent of UTF-8 text at an em size of size_px. Ascent and descent are the font's, not
  /// the string's, so labels of one size share a baseline grid.
  TextExtent Measure(std::string_view utf8, double size_px) const;
  /// Draws with the baseline's left end at `origin`. `vertical` rotates the text by 90°
  /// counter-clockwise (reading bottom to top, as a y-axis label); then origin is the
  /// baseline's lower end.
  void Draw(cv::Mat& image, std::string_view utf8, Point origin, double size_px, Color color,
            bool vertical) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// ASCII rendering of UTF-8 text for the Hershey font: U+2212 → "-", "±" → "+/-",
/// "ε" → "eps", "×" → "x", "μ" → "mu", "°" → "deg", superscripts → "^…", subscripts → plain
/// digits/letters, anything else non-ASCII → "?".
std::string TransliterateToAscii(std::string_view utf8);

}  // namespace fhc::plot
