// Export of an engine to fuzzylite's FLL and MATLAB's .fis (Version 2.0) text, so the same
// coordinator can be loaded, inspected and cross-checked in other tools.
//
// Numbers are written in the shortest form that reads back to the same double, so
// metre-scale parameters (3e-3 m) lose nothing. `unit_scale` multiplies every value of every
// variable (ranges, vertices, Gaussian mean and sigma, defaults): exporting a metre engine
// with unit_scale = 1000 gives a millimetre engine, whose signals are far above fuzzylite's
// default 1e-6 comparison tolerance (fl::fuzzylite::macheps). Open shoulders are written as
// "-inf"/"inf", which both fuzzylite (Op::toScalar) and MATLAB (str2num) read, unless
// `closed_shoulders` asks for finite vertices (Octave's fuzzy-logic-toolkit refuses infinite
// and repeated trapmf vertices); ramps become trapmf in .fis (MATLAB has no ramp). The .fis format
// has no per-output default value: MATLAB returns the range midpoint when no rule fires, fuzzylite
// NaN — an engine whose rule base is complete (as the coordinator's) never meets that case.
#pragma once

#include <string>

#include "fhc/fuzzy/engine.h"
#include "fhc/fuzzy/spec.h"

namespace fhc::fuzzy {

struct ExportOptions {
  double unit_scale = 1.0;
  /// Centroid resolution written for outputs that fhc defuzzifies exactly (other tools
  /// only sample); outputs with a sampled centroid keep their own resolution.
  int centroid_resolution = 1000;
  /// Write every open shoulder and ramp as a trapezoid whose plateau runs to the variable's
  /// range end and whose outer foot lies kShoulderFoot of the range width beyond it:
  /// strictly increasing vertices, no infinities, so MATLAB, Octave's toolkit (trapmf needs
  /// a < b and c < d) and fuzzylite all read it. Within the range the membership is the
  /// open shoulder's exactly; outside it drops to 0 (an input outside its range is outside
  /// the file's contract). Needs the shoulder's inner vertices inside the range.
  bool closed_shoulders = false;
  /// FLL only: `lock-range: true` on the inputs, so fuzzylite clamps an input to its range —
  /// with closed shoulders that reproduces the open shoulders for every input.
  bool lock_input_range = false;
  /// Free text: FLL `description:`, .fis comment lines ("% ...") before [System]. One line.
  std::string description = {};
};

/// Where a closed shoulder's outer foot lies beyond the range, as a fraction of its width.
inline constexpr double kShoulderFoot = 1e-3;

std::string ExportFll(const EngineSpec<double>& spec, const ExportOptions& options = {});
std::string ExportFis(const EngineSpec<double>& spec, const ExportOptions& options = {});

template <typename T, EngineCapacity C>
std::string ExportFll(const Engine<T, C>& engine, const ExportOptions& options = {}) {
  return ExportFll(Describe(engine), options);
}
template <typename T, EngineCapacity C>
std::string ExportFis(const Engine<T, C>& engine, const ExportOptions& options = {}) {
  return ExportFis(Describe(engine), options);
}

}  // namespace fhc::fuzzy
