// The whole fuzzy coordinator as files other tools evaluate (fuzzylite FLL, MATLAB/Octave
// .fis): one engine per switch state, plus a YAML sidecar with the switch thresholds and the
// parameters, which fhc reads back (ReadCoordinatorSidecar). And the point-by-point
// evaluation (`fhc-tune eval`) a user compares with fuzzylite or MATLAB's evalfis.
//
// Files for a prefix P (e.g. out/fhc_coordinator):
//   P_engaged.fll / P_engaged.fis        engine fhc_coordinator_engaged    (e_A band h·ε)
//   P_disengaged.fll / P_disengaged.fis  engine fhc_coordinator_disengaged (e_A band ε)
//   P.yaml                               the sidecar: unit, resolution, ε, h·ε, file names,
//                                        and the coordinator section of a control file
// Every value is written in the chosen unit (mm or m) in shortest round-trip form.
// Shoulders are closed at the variable ranges (fuzzy/export.h): within the ranges the files
// are the coordinator exactly; FLL inputs are range-locked so fuzzylite clamps, MATLAB and
// Octave users clamp inputs to the ranges themselves. The switch itself (engage at
// |e_A| >= ε, release at |e_A| <= h·ε, output gated to 0 while disengaged) is not a
// fuzzy-engine construct: it is stated in each file's description and in the sidecar.
#pragma once

#include <filesystem>
#include <istream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "fhc/coord/params.h"

namespace fhc::tune {

/// mm (default) or m; `scale` multiplies metres into the unit.
struct LengthUnit {
  std::string name = "mm";
  double scale = 1000.0;
};
/// "mm" | "m"; anything else is Error(kUsage) naming `option`.
LengthUnit ParseLengthUnit(const std::string& text, const std::string& option);

struct CoordinatorExportOptions {
  bool fll = true;
  bool fis = false;
  LengthUnit unit;
  /// Centroid resolution: FLL `Centroid N`; for .fis (which has no field for it) the
  /// description and sidecar name it as evalfis' number of points.
  int resolution = 1000;
};
/// "fll" | "fis" | "fll,fis" into the two flags; otherwise Error(kUsage).
void ParseExportFormats(const std::string& text, CoordinatorExportOptions& options);

/// What the sidecar holds (read back by ReadCoordinatorSidecar).
struct CoordinatorSidecar {
  std::string unit = "mm";
  int centroid_resolution = 1000;
  double epsilon = 0;                             ///< [m] engage at |e_A| >= ε
  double release_threshold = 0;                   ///< [m] release at |e_A| <= h·ε
  std::map<std::string, std::string> engaged;     ///< format -> file name (beside the sidecar)
  std::map<std::string, std::string> disengaged;  ///< format -> file name
  coord::CoordinatorParams<double> params;
};

/// The files for prefix stem `stem` (file names without directory) and their text.
std::vector<std::pair<std::string, std::string>> CoordinatorFiles(
    const coord::CoordinatorParams<double>& params, const CoordinatorExportOptions& options,
    const std::string& stem);
/// Writes CoordinatorFiles beside `prefix` (its directory must exist); kCantCreate.
/// Returns the paths written.
std::vector<std::filesystem::path> WriteCoordinatorFiles(
    const coord::CoordinatorParams<double>& params, const CoordinatorExportOptions& options,
    const std::filesystem::path& prefix);
/// Reads a sidecar: kNoInput when missing, kConfig when malformed.
CoordinatorSidecar ReadCoordinatorSidecar(const std::filesystem::path& file);

/// The fuzzy coordinator of a control or coordinator.yaml file with `--set` overrides
/// (keys as in the tune command: control.coordinator.r_max=4mm). A crisp/none coordinator
/// is Error(kConfig): it has no fuzzy engine.
coord::CoordinatorParams<double> ReadCoordinatorConfig(const std::string& config,
                                                       const std::vector<std::string>& overrides);

/// The coordinator of an exported (possibly edited) pair: the sidecar and the engine files
/// of `format` (fll | fis) it names. The parameters are recovered from the files (the
/// sidecar's exact values where a file value is theirs up to unit rounding, 1e-9 relative),
/// then the files must be what those parameters export to (names, rules, every vertex to
/// 1e-9 of the range): otherwise Error(kConfig) naming the file and what no longer has the
/// coordinator's structure. Also kConfig when the engines' bands and the sidecar's switch
/// thresholds disagree; kNoInput for a missing file.
coord::CoordinatorParams<double> ImportCoordinator(const std::filesystem::path& sidecar,
                                                   const std::string& format);

struct CoordinatorEvaluation {
  std::string csv;  ///< the input columns, then R1, R2, in_range
  std::size_t rows = 0;
  std::size_t out_of_range = 0;  ///< rows with an input outside the exported ranges
};
/// CSV with columns e_A, e_1, e_2 (in `unit`) and engaged (0/1) in any order, other columns
/// passed through: R1, R2 (in `unit`) of the engine of that switch state, as the exported
/// files evaluate, and in_range (1 when every input lies within the exported ranges).
/// kDataError naming `source` and the line on a malformed row or missing column.
CoordinatorEvaluation EvaluateCoordinatorCsv(const coord::CoordinatorParams<double>& params,
                                             const LengthUnit& unit, std::istream& in,
                                             const std::string& source);

}  // namespace fhc::tune
