#include "fhc/plot/render.h"

#include <png.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "fhc/core/atomic_file.h"
#include "fhc/core/status.h"
#include "fhc/plot/markup.h"

namespace fhc::plot {

// Dash patterns in multiples of the line width (on, off, on, off, ...), shared by both
// backends so a dashed marker looks the same in PNG and SVG.
std::vector<double> DashPattern(LineStyle style) {
  switch (style) {
    case LineStyle::kDashed:
      return {4.0, 2.5};
    case LineStyle::kDotted:
      return {1.0, 1.8};
    case LineStyle::kDashDot:
      return {4.0, 2.0, 1.0, 2.0};
    case LineStyle::kSolid:
      break;
  }
  return {};
}

namespace {

// Cuts a polyline into its "on" dashes, continuing the pattern across vertices.
Pieces SplitDashes(const Pieces& pieces, const std::vector<double>& pattern, double width) {
  Pieces out;
  for (const auto& piece : pieces) {
    std::size_t k = 0;
    double left = pattern[0] * width;
    bool on = true;
    std::vector<Point> run;
    if (piece.size() == 1) {
      out.push_back(piece);
      continue;
    }
    run.push_back(piece[0]);
    for (std::size_t i = 1; i < piece.size(); ++i) {
      Point a = piece[i - 1];
      const Point b = piece[i];
      double seg = std::hypot(b.x - a.x, b.y - a.y);
      while (seg > left) {
        const double t = left / seg;
        a = Point{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
        seg -= left;
        if (on) {
          run.push_back(a);
          out.push_back(std::move(run));
          run.clear();
        } else {
          run.push_back(a);
        }
        on = !on;
        k = (k + 1) % pattern.size();
        left = pattern[k] * width;
      }
      left -= seg;
      if (on) run.push_back(b);
    }
    if (on && run.size() >= 2) out.push_back(std::move(run));
  }
  return out;
}

cv::Scalar Bgr(Color c) { return cv::Scalar(c.b, c.g, c.r); }

// Sub-pixel vertices: OpenCV's shift argument takes fixed point with 4 fractional bits.
constexpr int kShift = 4;
constexpr double kFixed = 16.0;

cv::Point Fixed(Point p) {
  return cv::Point(static_cast<int>(std::lround(p.x * kFixed)),
                   static_cast<int>(std::lround(p.y * kFixed)));
}

void BlendRect(cv::Mat& img, const Rect& r, Color c) {
  const cv::Rect pixels =
      cv::Rect(cv::Point(static_cast<int>(std::lround(r.x)), static_cast<int>(std::lround(r.y))),
               cv::Point(static_cast<int>(std::lround(r.Right())),
                         static_cast<int>(std::lround(r.Bottom())))) &
      cv::Rect(0, 0, img.cols, img.rows);
  if (pixels.width <= 0 || pixels.height <= 0) return;
  cv::Mat roi = img(pixels);
  if (c.alpha >= 1.0) {
    roi.setTo(Bgr(c));
    return;
  }
  cv::Mat fill(roi.size(), roi.type(), Bgr(c));
  cv::addWeighted(roi, 1.0 - c.alpha, fill, c.alpha, 0.0, roi);
}

void DrawStroke(cv::Mat& img, const Stroke& s) {
  const std::vector<double> pattern = DashPattern(s.style);
  const Pieces pieces = pattern.empty() ? s.pieces : SplitDashes(s.pieces, pattern, s.width_px);
  const int thickness = std::max(1, static_cast<int>(std::lround(s.width_px)));
  std::vector<std::vector<cv::Point>> lines;
  std::vector<cv::Point> dots;
  for (const auto& piece : pieces) {
    if (piece.size() == 1) {
      dots.push_back(Fixed(piece[0]));
      continue;
    }
    std::vector<cv::Point> line;
    line.reserve(piece.size());
    for (const Point& p : piece) line.push_back(Fixed(p));
    lines.push_back(std::move(line));
  }
  cv::Mat target = img;
  cv::Mat overlay;
  if (s.color.alpha < 1.0) {
    overlay = img.clone();
    target = overlay;
  }
  if (!lines.empty())
    cv::polylines(target, lines, false, Bgr(s.color), thickness, cv::LINE_AA, kShift);
  const int radius = static_cast<int>(std::lround(0.5 * s.width_px * kFixed));
  for (const cv::Point& d : dots)
    cv::circle(target, d, std::max(radius, 8), Bgr(s.color), cv::FILLED, cv::LINE_AA, kShift);
  if (s.color.alpha < 1.0)
    cv::addWeighted(img, 1.0 - s.color.alpha, overlay, s.color.alpha, 0.0, img);
}

std::string F(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string Paint(const char* attribute, Color c) {
  std::string s = std::string(" ") + attribute + "=\"" + c.HexString() + "\"";
  if (c.alpha < 1.0) s += std::string(" ") + attribute + "-opacity=\"" + F(c.alpha) + "\"";
  return s;
}

// Whole or absent: a temporary renamed into place (a full disk leaves the old figure or none,
// never a truncated one; a symlink at either name is never written through), and the error
// names the file, the step and the system's reason.
void WriteFile(const std::filesystem::path& path, const char* data, std::size_t size) {
  WriteFileAtomically(path, std::string_view(data, size));
}

}  // namespace

cv::Mat RenderPng(const Layout& layout, const TextEngine& text) {
  cv::Mat img(layout.height_px, layout.width_px, CV_8UC3, cv::Scalar::all(255));
  for (const Primitive& prim : layout.primitives) {
    if (const auto* r = std::get_if<FillRect>(&prim)) {
      BlendRect(img, r->rect, r->color);
    } else if (const auto* s = std::get_if<Stroke>(&prim)) {
      DrawStroke(img, *s);
    } else if (const auto* d = std::get_if<Dots>(&prim)) {
      for (const Point& c : d->centers) {
        cv::circle(img, Fixed(c), static_cast<int>(std::lround(d->radius_px * kFixed)),
                   Bgr(d->color), cv::FILLED, cv::LINE_AA, kShift);
      }
    } else if (const auto* t = std::get_if<Text>(&prim)) {
      const double shift = t->align == TextAlign::kLeft     ? 0.0
                           : t->align == TextAlign::kCenter ? 0.5 * t->width_px
                                                            : t->width_px;
      Point origin = t->anchor;
      if (t->vertical) {
        origin.y += shift;
      } else {
        origin.x -= shift;
      }
      text.Draw(img, t->utf8, origin, t->size_px, t->color, t->vertical);
    }
  }
  return img;
}

std::string RenderSvg(const Layout& layout) {
  std::string out;
  out.reserve(64 * 1024);
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" +
         std::to_string(layout.width_px) + "\" height=\"" + std::to_string(layout.height_px) +
         "\" viewBox=\"0 0 " + std::to_string(layout.width_px) + " " +
         std::to_string(layout.height_px) + "\">\n";
  out += "<rect x=\"0\" y=\"0\" width=\"" + std::to_string(layout.width_px) + "\" height=\"" +
         std::to_string(layout.height_px) + "\" fill=\"#ffffff\"/>\n";
  for (const Primitive& prim : layout.primitives) {
    if (const auto* r = std::get_if<FillRect>(&prim)) {
      out += "<rect x=\"" + F(r->rect.x) + "\" y=\"" + F(r->rect.y) + "\" width=\"" +
             F(r->rect.width) + "\" height=\"" + F(r->rect.height) + "\"" +
             Paint("fill", r->color) + "/>\n";
    } else if (const auto* s = std::get_if<Stroke>(&prim)) {
      if (s->pieces.empty()) continue;
      out += "<path";
      if (s->series >= 0) {
        out += " class=\"series\" data-panel=\"" + std::to_string(s->panel) + "\" data-series=\"" +
               std::to_string(s->series) + "\" data-label=\"" + EscapeMarkup(s->label) + "\"";
      }
      out += " d=\"";
      for (const auto& piece : s->pieces) {
        out += "M" + F(piece[0].x) + " " + F(piece[0].y);
        if (piece.size() == 1) out += "l0 0";  // a dot: round caps draw it
        for (std::size_t i = 1; i < piece.size(); ++i)
          out += "L" + F(piece[i].x) + " " + F(piece[i].y);
      }
      out += "\" fill=\"none\"" + Paint("stroke", s->color) + " stroke-width=\"" + F(s->width_px) +
             "\" stroke-linejoin=\"round\" stroke-linecap=\"" +
             (s->series >= 0 ? "round" : "butt") + "\"";
      const std::vector<double> pattern = DashPattern(s->style);
      if (!pattern.empty()) {
        out += " stroke-dasharray=\"";
        for (std::size_t i = 0; i < pattern.size(); ++i)
          out += (i ? "," : "") + F(pattern[i] * s->width_px);
        out += "\"";
      }
      out += "/>\n";
    } else if (const auto* d = std::get_if<Dots>(&prim)) {
      out += "<g class=\"series-points\"" + Paint("fill", d->color) + ">";
      for (const Point& c : d->centers) {
        out +=
            "<circle cx=\"" + F(c.x) + "\" cy=\"" + F(c.y) + "\" r=\"" + F(d->radius_px) + "\"/>";
      }
      out += "</g>\n";
    } else if (const auto* t = std::get_if<Text>(&prim)) {
      const char* anchor = t->align == TextAlign::kLeft     ? "start"
                           : t->align == TextAlign::kCenter ? "middle"
                                                            : "end";
      out += "<text x=\"" + F(t->anchor.x) + "\" y=\"" + F(t->anchor.y) + "\"";
      if (t->vertical)
        out += " transform=\"rotate(-90 " + F(t->anchor.x) + " " + F(t->anchor.y) + ")\"";
      out += " font-family=\"DejaVu Sans, Verdana, sans-serif\" font-size=\"" + F(t->size_px) +
             "\"" + Paint("fill", t->color) + " text-anchor=\"" + anchor + "\">" +
             EscapeMarkup(t->utf8) + "</text>\n";
    }
  }
  out += "</svg>\n";
  return out;
}

namespace {

// libpng reports errors by longjmp to the setjmp in WritePng; nothing with a destructor lives
// in that frame (the output vector belongs to the caller).
void AppendPngBytes(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  try {
    out->insert(out->end(), data, data + length);
  } catch (...) {
    png_error(png, "out of memory");
  }
}

void FlushNothing(png_structp) {}

// The 8-bit image (gray, BGR or BGRA, as OpenCV lays them out) as PNG bytes appended to
// `out`: zlib level 3 with the run-length strategy (what fhc used through cv::imencode).
// Returns false with libpng's message in `error` when encoding failed.
bool WritePng(const cv::Mat& image, std::vector<unsigned char>* out, const char** error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (png == nullptr) {
    *error = "png_create_write_struct failed";
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    *error = "libpng failed";
    return false;
  }
  png_set_write_fn(png, out, AppendPngBytes, FlushNothing);
  const int channels = image.channels();
  const int color = channels == 1   ? PNG_COLOR_TYPE_GRAY
                    : channels == 3 ? PNG_COLOR_TYPE_RGB
                                    : PNG_COLOR_TYPE_RGB_ALPHA;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols),
               static_cast<png_uint_32>(image.rows), 8, color, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);
  png_set_compression_strategy(png, 3);  // Z_RLE
  png_write_info(png, info);
  if (channels >= 3) png_set_bgr(png);
  for (int y = 0; y < image.rows; ++y) {
    png_write_row(png, const_cast<png_bytep>(image.ptr<unsigned char>(y)));
  }
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

std::vector<unsigned char> EncodePng(const cv::Mat& image) {
  const std::string what = "PNG encoding of a " + std::to_string(image.cols) + "×" +
                           std::to_string(image.rows) + " figure";
  if (image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3 && image.channels() != 4) || image.empty()) {
    throw Error(ExitCode::kSoftware, what + ": not an 8-bit gray, BGR or BGRA image");
  }
  std::vector<unsigned char> bytes;
  bytes.reserve(static_cast<std::size_t>(image.total()) / 4);
  const char* error = "";
  if (!WritePng(image, &bytes, &error))
    throw Error(ExitCode::kSoftware, what + " failed: " + error);
  return bytes;
}

RenderedFigure RenderFigure(const Figure& figure, const RenderOptions& options, bool png, bool svg,
                            bool pdf) {
  options.Validate();
  RenderedFigure r;
  const TextEngine text(options.font_path, options.force_hershey, &r.warnings);
  r.layout = ComputeLayout(figure, options, text);
  r.layout.warnings = r.warnings;
  if (png) r.png = RenderPng(r.layout, text);
  if (svg) r.svg = RenderSvg(r.layout);
  if (pdf) r.pdf = RenderPdf(r.layout, options.dpi);
  return r;
}

std::vector<std::string> WriteFigure(const Figure& figure, const RenderOptions& options,
                                     const std::filesystem::path& stem, bool png, bool svg,
                                     bool pdf) {
  RenderedFigure r = RenderFigure(figure, options, png, svg, pdf);
  if (png) {
    const std::vector<unsigned char> bytes = EncodePng(r.png);
    std::filesystem::path p = stem;
    p += ".png";
    WriteFile(p, reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
  if (svg) {
    std::filesystem::path p = stem;
    p += ".svg";
    WriteFile(p, r.svg.data(), r.svg.size());
  }
  if (pdf) {
    std::filesystem::path p = stem;
    p += ".pdf";
    WriteFile(p, r.pdf.data(), r.pdf.size());
  }
  return r.warnings;
}

}  // namespace fhc::plot
