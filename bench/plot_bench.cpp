// Figure rendering speed. The bar: all paper figures from two 20 s sessions in
// ≤ 1.5 s wall. Here: eight time plots (Figs. 8–15) of 20 000 samples each (20 s at 1 kHz),
// laid out once and rendered to PNG (encoded in memory, as written to disk) and SVG.
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "fhc/plot/builders.h"
#include "fhc/plot/render.h"

namespace {

using fhc::plot::Figure;

struct Session {
  std::vector<double> t;
  std::vector<std::vector<double>> errors;  // robot 1 x/y, robot 2 x/y (m)
};

Session MakeSession(double gain) {
  Session s;
  const std::size_t n = 20000;
  s.errors.assign(4, std::vector<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 1e-3 * static_cast<double>(i);
    s.t.push_back(t);
    const double load =
        t > 8.0 ? gain * 0.004 * std::exp(-(t - 8.0) / 0.6) * std::sin(6.0 * (t - 8.0)) : 0.0;
    for (std::size_t k = 0; k < 4; ++k) {
      s.errors[k][i] =
          0.0008 * std::sin((1.0 + 0.2 * k) * t) + 0.0002 * std::sin(40.0 * t + k) + load;
    }
  }
  return s;
}

std::vector<Figure> PaperTimeFigures() {
  static const Session without = MakeSession(1.0), with = MakeSession(0.4);
  static const std::vector<double> load = {8.0};
  std::vector<Figure> figures;
  for (const Session* s : {&without, &with}) {
    for (std::size_t k = 0; k < 4; ++k) {
      figures.push_back(fhc::plot::TrackingErrorFigure({s->t, s->errors[k], "run"},
                                                       "tracking error", "tracking error e", load));
    }
  }
  return figures;
}

void BM_EightTimePlotsPngAndSvg(benchmark::State& state) {
  const std::vector<Figure> figures = PaperTimeFigures();
  const fhc::plot::RenderOptions options;
  std::size_t bytes = 0;
  for (auto _ : state) {
    for (const Figure& f : figures) {
      const fhc::plot::RenderedFigure r = fhc::plot::RenderFigure(f, options, true, true);
      bytes = fhc::plot::EncodePng(r.png).size() + r.svg.size();
      benchmark::DoNotOptimize(bytes);
    }
  }
  state.counters["bytes_per_figure"] = static_cast<double>(bytes);
}
BENCHMARK(BM_EightTimePlotsPngAndSvg)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// The parts of one figure, to see where the time goes.
void BM_LayoutOnly(benchmark::State& state) {
  const Figure f = PaperTimeFigures().front();
  const fhc::plot::RenderOptions options;
  const fhc::plot::TextEngine text(options.font_path, false, nullptr);
  for (auto _ : state) benchmark::DoNotOptimize(fhc::plot::ComputeLayout(f, options, text));
}
BENCHMARK(BM_LayoutOnly)->Unit(benchmark::kMillisecond);

void BM_RasterOnly(benchmark::State& state) {
  const Figure f = PaperTimeFigures().front();
  const fhc::plot::RenderOptions options;
  const fhc::plot::TextEngine text(options.font_path, false, nullptr);
  const fhc::plot::Layout layout = fhc::plot::ComputeLayout(f, options, text);
  for (auto _ : state) benchmark::DoNotOptimize(fhc::plot::RenderPng(layout, text));
}
BENCHMARK(BM_RasterOnly)->Unit(benchmark::kMillisecond);

void BM_PngEncode(benchmark::State& state) {
  const Figure f = PaperTimeFigures().front();
  const fhc::plot::RenderedFigure r =
      fhc::plot::RenderFigure(f, fhc::plot::RenderOptions{}, true, false);
  const int level = static_cast<int>(state.range(0));
  for (auto _ : state) {
    std::vector<uchar> png;
    cv::imencode(".png", r.png, png, {cv::IMWRITE_PNG_COMPRESSION, level});
    state.counters["bytes"] = static_cast<double>(png.size());
  }
}
BENCHMARK(BM_PngEncode)->Arg(1)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond);

void BM_SvgOnly(benchmark::State& state) {
  const Figure f = PaperTimeFigures().front();
  const fhc::plot::RenderedFigure r =
      fhc::plot::RenderFigure(f, fhc::plot::RenderOptions{}, false, false);
  for (auto _ : state) benchmark::DoNotOptimize(fhc::plot::RenderSvg(r.layout));
}
BENCHMARK(BM_SvgOnly)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
