// The PDF backend: the layout's display list through cairo's PDF surface, in the layout's
// pixel coordinates scaled to points (72/dpi), so the page has the figure's physical size.
#include <cairo-pdf.h>
#include <cairo.h>

#include <cmath>
#include <memory>
#include <string>

#include "fhc/core/status.h"
#include "fhc/plot/render.h"

namespace fhc::plot {
namespace {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};

cairo_status_t AppendTo(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void SetColor(cairo_t* cr, Color c) {
  cairo_set_source_rgba(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0, c.alpha);
}

void DrawStroke(cairo_t* cr, const Stroke& s) {
  if (s.pieces.empty()) return;
  SetColor(cr, s.color);
  cairo_set_line_width(cr, s.width_px);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, s.series >= 0 ? CAIRO_LINE_CAP_ROUND : CAIRO_LINE_CAP_BUTT);
  std::vector<double> dashes = DashPattern(s.style);
  for (double& d : dashes) d *= s.width_px;
  cairo_set_dash(cr, dashes.data(), static_cast<int>(dashes.size()), 0.0);
  for (const auto& piece : s.pieces) {
    cairo_move_to(cr, piece[0].x, piece[0].y);
    if (piece.size() == 1) {
      // A dot: a zero-length segment drawn with round caps.
      cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
      cairo_line_to(cr, piece[0].x, piece[0].y);
    }
    for (std::size_t i = 1; i < piece.size(); ++i) cairo_line_to(cr, piece[i].x, piece[i].y);
  }
  cairo_stroke(cr);
}

void DrawText(cairo_t* cr, const Text& t) {
  SetColor(cr, t.color);
  cairo_set_font_size(cr, t.size_px);
  // Aligned by the layout's measured width, so the text sits where the layout's boxes are.
  const double shift = t.align == TextAlign::kLeft     ? 0.0
                       : t.align == TextAlign::kCenter ? 0.5 * t.width_px
                                                       : t.width_px;
  cairo_save(cr);
  cairo_translate(cr, t.anchor.x, t.anchor.y);
  if (t.vertical) cairo_rotate(cr, -M_PI / 2.0);
  cairo_move_to(cr, -shift, 0.0);
  cairo_show_text(cr, t.utf8.c_str());
  cairo_restore(cr);
}

}  // namespace

std::string RenderPdf(const Layout& layout, double dpi) {
  std::string bytes;
  const double scale = 72.0 / dpi;
  {
    std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(cairo_pdf_surface_create_for_stream(
        AppendTo, &bytes, layout.width_px * scale, layout.height_px * scale));
    std::unique_ptr<cairo_t, ContextDeleter> context(cairo_create(surface.get()));
    cairo_t* cr = context.get();
    cairo_scale(cr, scale, scale);
    cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
    cairo_paint(cr);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    for (const Primitive& prim : layout.primitives) {
      if (const auto* r = std::get_if<FillRect>(&prim)) {
        SetColor(cr, r->color);
        cairo_rectangle(cr, r->rect.x, r->rect.y, r->rect.width, r->rect.height);
        cairo_fill(cr);
      } else if (const auto* s = std::get_if<Stroke>(&prim)) {
        DrawStroke(cr, *s);
      } else if (const auto* d = std::get_if<Dots>(&prim)) {
        SetColor(cr, d->color);
        for (const Point& c : d->centers) {
          cairo_new_sub_path(cr);
          cairo_arc(cr, c.x, c.y, d->radius_px, 0.0, 2.0 * M_PI);
        }
        cairo_fill(cr);
      } else if (const auto* t = std::get_if<Text>(&prim)) {
        DrawText(cr, *t);
      }
    }
    cairo_show_page(cr);
    const cairo_status_t status = cairo_status(cr);
    cairo_surface_finish(surface.get());
    const cairo_status_t finished = cairo_surface_status(surface.get());
    if (status != CAIRO_STATUS_SUCCESS || finished != CAIRO_STATUS_SUCCESS) {
      throw Error(ExitCode::kSoftware,
                  std::string("PDF rendering failed (cairo): ") +
                      cairo_status_to_string(status != CAIRO_STATUS_SUCCESS ? status : finished));
    }
  }
  return bytes;
}

}  // namespace fhc::plot
