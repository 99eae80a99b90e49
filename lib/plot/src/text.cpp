#include "fhc/plot/text.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#if FHC_PLOT_HAVE_FREETYPE
#include <opencv2/freetype.hpp>
#endif

namespace fhc::plot {
namespace {

// DejaVu Sans metrics as fractions of the em: digits and capitals rise 0.729 em above the
// baseline, descenders reach 0.236 em below it (from the font's OS/2 table). Using the
// font's, not the string's, extents keeps tick labels on one baseline.
constexpr double kAscentEm = 0.729;
constexpr double kDescentEm = 0.236;

// Hershey simplex: getTextSize height is the cap height at the given scale.
constexpr int kHersheyFace = cv::FONT_HERSHEY_SIMPLEX;

int HersheyThickness(double size_px) {
  return std::max(1, static_cast<int>(std::lround(size_px / 16.0)));
}

double HersheyScale(double size_px) {
  return cv::getFontScaleFromHeight(kHersheyFace,
                                    std::max(1, static_cast<int>(std::lround(kAscentEm * size_px))),
                                    HersheyThickness(size_px));
}

cv::Scalar Bgr(Color c) { return cv::Scalar(c.b, c.g, c.r); }

// Decodes one UTF-8 code point at s[*i] and advances *i; malformed bytes give U+FFFD.
char32_t NextCodePoint(std::string_view s, std::size_t* i) {
  const auto c0 = static_cast<unsigned char>(s[*i]);
  int extra = 0;
  char32_t cp = 0;
  if (c0 < 0x80) {
    ++*i;
    return c0;
  } else if ((c0 & 0xE0) == 0xC0) {
    extra = 1;
    cp = c0 & 0x1F;
  } else if ((c0 & 0xF0) == 0xE0) {
    extra = 2;
    cp = c0 & 0x0F;
  } else if ((c0 & 0xF8) == 0xF0) {
    extra = 3;
    cp = c0 & 0x07;
  } else {
    ++*i;
    return 0xFFFD;
  }
  if (*i + extra >= s.size()) {
    *i = s.size();
    return 0xFFFD;
  }
  for (int k = 1; k <= extra; ++k) {
    const auto c = static_cast<unsigned char>(s[*i + k]);
    if ((c & 0xC0) != 0x80) {
      *i += k;
      return 0xFFFD;
    }
    cp = (cp << 6) | (c & 0x3F);
  }
  *i += extra + 1;
  return cp;
}

}  // namespace

std::string TransliterateToAscii(std::string_view utf8) {
  static const std::map<char32_t, const char*> kMap = {
      {0x2212, "-"},   {0x2013, "-"},     {0x2014, "--"}, {0x00B1, "+/-"}, {0x03B5, "eps"},
      {0x03F5, "eps"}, {0x00D7, "x"},     {0x03BC, "mu"}, {0x00B5, "u"},   {0x00B0, "deg"},
      {0x00B7, "*"},   {0x2248, "~"},     {0x2264, "<="}, {0x2265, ">="},  {0x0394, "D"},
      {0x03C4, "tau"}, {0x03B8, "theta"}, {0x2032, "'"},  {0x00A0, " "},   {0x2009, " "}};
  static const std::map<char32_t, char> kSuper = {
      {0x2070, '0'}, {0x00B9, '1'}, {0x00B2, '2'}, {0x00B3, '3'}, {0x2074, '4'}, {0x2075, '5'},
      {0x2076, '6'}, {0x2077, '7'}, {0x2078, '8'}, {0x2079, '9'}, {0x207B, '-'}, {0x207A, '+'}};
  static const std::map<char32_t, char> kSub = {
      {0x2080, '0'}, {0x2081, '1'}, {0x2082, '2'}, {0x2083, '3'}, {0x2084, '4'}, {0x2085, '5'},
      {0x2086, '6'}, {0x2087, '7'}, {0x2088, '8'}, {0x2089, '9'}, {0x2090, 'a'}, {0x2091, 'e'},
      {0x2093, 'x'}, {0x1D67, 'y'}, {0x1D62, 'i'}, {0x2099, 'n'}};
  std::string out;
  bool in_super = false;
  std::size_t i = 0;
  while (i < utf8.size()) {
    const char32_t cp = NextCodePoint(utf8, &i);
    if (auto s = kSuper.find(cp); s != kSuper.end()) {
      if (!in_super) out += '^';
      in_super = true;
      out += s->second;
      continue;
    }
    in_super = false;
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (auto m = kMap.find(cp); m != kMap.end()) {
      out += m->second;
    } else if (auto b = kSub.find(cp); b != kSub.end()) {
      out += b->second;
    } else {
      out += '?';
    }
  }
  return out;
}

struct TextEngine::Impl {
#if FHC_PLOT_HAVE_FREETYPE
  cv::Ptr<cv::freetype::FreeType2> freetype;
#endif
  bool UsesFreeType() const {
#if FHC_PLOT_HAVE_FREETYPE
    return !freetype.empty();
#else
    return false;
#endif
  }
};

TextEngine::TextEngine(const std::string& font_path, bool force_hershey,
                       std::vector<std::string>* warnings)
    : impl_(std::make_unique<Impl>()) {
  auto warn = [&](const std::string& w) {
    if (warnings != nullptr) warnings->push_back(w);
  };
  if (force_hershey) {
    warn("text is drawn with OpenCV's Hershey font (FreeType disabled by option): ASCII only");
    return;
  }
#if FHC_PLOT_HAVE_FREETYPE
  std::error_code ec;
  if (!std::filesystem::is_regular_file(font_path, ec)) {
    warn("font '" + font_path +
         "' not found (Debian package fonts-dejavu-core); text falls back "
         "to OpenCV's Hershey font: ASCII only");
    return;
  }
  try {
    auto ft = cv::freetype::createFreeType2();
    ft->loadFontData(font_path, 0);
    impl_->freetype = ft;
  } catch (const cv::Exception& e) {
    warn("FreeType cannot load font '" + font_path + "' (" + e.what() +
         "); text falls back to OpenCV's Hershey font: ASCII only");
  }
#else
  (void)font_path;
  warn(
      "OpenCV was built without the freetype module; text falls back to OpenCV's Hershey "
      "font: ASCII only");
#endif
}

TextEngine::~TextEngine() = default;

bool TextEngine::UsesFreeType() const { return impl_->UsesFreeType(); }

TextExtent TextEngine::Measure(std::string_view utf8, double size_px) const {
  TextExtent e;
  e.ascent = kAscentEm * size_px;
  e.descent = kDescentEm * size_px;
  if (utf8.empty()) return e;
  int baseline = 0;
#if FHC_PLOT_HAVE_FREETYPE
  if (impl_->UsesFreeType()) {
    const cv::Size s = impl_->freetype->getTextSize(
        std::string(utf8), static_cast<int>(std::lround(size_px)), -1, &baseline);
    e.width = s.width;
    return e;
  }
#endif
  const cv::Size s = cv::getTextSize(TransliterateToAscii(utf8), kHersheyFace,
                                     HersheyScale(size_px), HersheyThickness(size_px), &baseline);
  e.width = s.width;
  return e;
}

void TextEngine::Draw(cv::Mat& image, std::string_view utf8, Point origin, double size_px,
                      Color color, bool vertical) const {
  if (utf8.empty()) return;
  const TextExtent e = Measure(utf8, size_px);
  auto draw_horizontal = [&](cv::Mat& target, cv::Point org) {
#if FHC_PLOT_HAVE_FREETYPE
    if (impl_->UsesFreeType()) {
      // bottomLeftOrigin = true places `org` on the baseline's left end.
      impl_->freetype->putText(target, std::string(utf8), org,
                               static_cast<int>(std::lround(size_px)), Bgr(color), -1, cv::LINE_AA,
                               true);
      return;
    }
#endif
    cv::putText(target, TransliterateToAscii(utf8), org, kHersheyFace, HersheyScale(size_px),
                Bgr(color), HersheyThickness(size_px), cv::LINE_AA);
  };
  if (!vertical) {
    draw_horizontal(image, cv::Point(static_cast<int>(std::lround(origin.x)),
                                     static_cast<int>(std::lround(origin.y))));
    return;
  }
  // Vertical: take the target region, turn it so the text runs left to right, draw, and
  // turn it back. Drawing onto the real background keeps FreeType's anti-aliasing blend.
  const int pad = static_cast<int>(std::ceil(0.15 * size_px));
  const int w = static_cast<int>(std::ceil(e.width)) + 2 * pad;
  const int h = static_cast<int>(std::ceil(e.ascent + e.descent)) + 2 * pad;
  cv::Rect region(static_cast<int>(std::lround(origin.x - e.ascent)) - pad,
                  static_cast<int>(std::lround(origin.y - e.width)) - pad, h, w);
  const cv::Rect clipped = region & cv::Rect(0, 0, image.cols, image.rows);
  if (clipped.width <= 0 || clipped.height <= 0) return;
  cv::Mat canvas(w, h, image.type(), cv::Scalar::all(255));
  image(clipped).copyTo(canvas(clipped - region.tl()));
  cv::Mat turned;
  cv::rotate(canvas, turned, cv::ROTATE_90_CLOCKWISE);
  // In the turned canvas the baseline is `ascent` below the top and the text starts at
  // the far end of the region's bottom edge.
  draw_horizontal(turned, cv::Point(pad, pad + static_cast<int>(std::lround(e.ascent))));
  cv::rotate(turned, canvas, cv::ROTATE_90_COUNTERCLOCKWISE);
  canvas(clipped - region.tl()).copyTo(image(clipped));
}

}  // namespace fhc::plot
