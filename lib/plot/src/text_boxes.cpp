// Text boxes of a finished layout and the check that none hides another.
#include <cmath>
#include <string>

#include "fhc/plot/layout.h"

namespace fhc::plot {
namespace {

// Boxes may touch: anti-aliasing and rounding give a pixel of slack before text collides.
constexpr double kSlackPx = 1.0;

std::string Quoted(const Text& t) { return "'" + t.utf8 + "'"; }

bool Overlap(const Rect& a, const Rect& b) {
  return a.x + kSlackPx < b.Right() && b.x + kSlackPx < a.Right() && a.y + kSlackPx < b.Bottom() &&
         b.y + kSlackPx < a.Bottom();
}

}  // namespace

Rect TextBox(const Text& t) {
  const double shift = t.align == TextAlign::kLeft     ? 0.0
                       : t.align == TextAlign::kCenter ? 0.5 * t.width_px
                                                       : t.width_px;
  if (t.vertical) {
    // Reading bottom to top: the advance runs towards −y, the ascent towards −x.
    const double bottom = t.anchor.y + shift;
    return Rect{t.anchor.x - t.ascent_px, bottom - t.width_px, t.ascent_px + t.descent_px,
                t.width_px};
  }
  return Rect{t.anchor.x - shift, t.anchor.y - t.ascent_px, t.width_px, t.ascent_px + t.descent_px};
}

std::string TextLayoutProblem(const Layout& layout) {
  // A plot area under 18 pt (6.35 mm) either way holds fewer than two readable ticks.
  for (std::size_t i = 0; i < layout.panels.size(); ++i) {
    const Rect& p = layout.panels[i].plot;
    const double min_px = 18.0 * layout.px_per_pt;
    if (p.width < min_px || p.height < min_px) {
      return "panel " + std::to_string(i + 1) + "'s plot area would be " +
             std::to_string(static_cast<int>(p.width)) + "×" +
             std::to_string(static_cast<int>(p.height)) + " px";
    }
  }
  std::vector<const Text*> texts;
  std::vector<Rect> boxes;
  for (const Primitive& prim : layout.primitives) {
    if (const auto* t = std::get_if<Text>(&prim); t != nullptr && !t->utf8.empty()) {
      texts.push_back(t);
      boxes.push_back(TextBox(*t));
    }
  }
  const Rect canvas{-kSlackPx, -kSlackPx, layout.width_px + 2 * kSlackPx,
                    layout.height_px + 2 * kSlackPx};
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Rect& b = boxes[i];
    if (b.x < canvas.x || b.y < canvas.y || b.Right() > canvas.Right() ||
        b.Bottom() > canvas.Bottom()) {
      return "the text " + Quoted(*texts[i]) + " would leave the image";
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (Overlap(b, boxes[j])) {
        return "the text " + Quoted(*texts[j]) + " would overlap " + Quoted(*texts[i]);
      }
    }
  }
  return "";
}

}  // namespace fhc::plot
