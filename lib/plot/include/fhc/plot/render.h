// The two backends and the one-call entry points.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "fhc/plot/figure.h"
#include "fhc/plot/layout.h"
#include "fhc/plot/text.h"

namespace fhc::plot {

/// Draws `layout` into a new 8-bit BGR image (width_px × height_px), anti-aliased.
cv::Mat RenderPng(const Layout& layout, const TextEngine& text);

/// The same layout as an SVG document (UTF-8). Each data series is one <path
/// class="series">, text is <text> in DejaVu Sans at the measured positions.
std::string RenderSvg(const Layout& layout);

/// The same layout as a vector PDF (cairo): one page of width_px × height_px pixels at `dpi`
/// (so a figure sized in mm is that size on paper), text in DejaVu Sans. Throws fhc::Error
/// kSoftware if cairo fails.
std::string RenderPdf(const Layout& layout, double dpi);

/// Dash pattern of a line style in multiples of the line width (on, off, ...); empty for
/// solid lines. Shared by the backends so a dashed line looks the same in every format.
std::vector<double> DashPattern(LineStyle style);

/// PNG bytes of an image at zlib level 3. Measured on the paper's time plots (1600×1000,
/// bench/plot_bench BM_PngEncode, CPU time on a loaded 2-core box): level 1 34 ms / 166 kB,
/// level 3 46 ms / 160 kB, OpenCV's default 6 57 ms / 136 kB; 3 keeps a full paper set well
/// inside the 1.5 s bar. Throws fhc::Error kSoftware if OpenCV cannot encode.
std::vector<unsigned char> EncodePng(const cv::Mat& image);

struct RenderedFigure {
  Layout layout;
  cv::Mat png;                        ///< empty unless requested
  std::string svg;                    ///< empty unless requested
  std::string pdf;                    ///< empty unless requested
  std::vector<std::string> warnings;  ///< e.g. the Hershey fallback
};

/// Lays out once and renders the requested formats.
RenderedFigure RenderFigure(const Figure& figure, const RenderOptions& options, bool png = true,
                            bool svg = true, bool pdf = false);

/// Renders and writes `stem`.png, `stem`.svg and/or `stem`.pdf (creating no directories). Returns
/// the warnings. Throws fhc::Error kCantCreate when a file cannot be opened, kIoError when a write
/// fails.
std::vector<std::string> WriteFigure(const Figure& figure, const RenderOptions& options,
                                     const std::filesystem::path& stem, bool png = true,
                                     bool svg = true, bool pdf = false);

}  // namespace fhc::plot
