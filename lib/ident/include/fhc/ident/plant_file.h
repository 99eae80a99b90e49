// plant.yaml: what fhc-fit writes and fhc-replay / fhc-tune read (DESIGN §9).
//
//   fhc_plant: 2
//   source_session: sessions/excite       validation_session: (same, last 25 % of the motion) |
//   path method: oe | ee verdict: accepted | rejected       reasons: [...]   (the fit quality gate,
//   gate.h; a file
//                                      without a verdict predates the gate)
//   robots:
//     robot1:
//       parameters: {P1: {value, sigma, unit, fixed, at_bound[, truth]}, ...}   (SI;
//                   sigma: unavailable when no covariance was computed or it failed)
//       structure: {gear_ratio: [N1, N2], resistance: [...], inductance, voltage_limit,
//                   current_smoothing, speed_smoothing, friction_smoothing}
//       correlations: [{a: p2, b: p3, r: 0.93}, ...]       (|r| > 0.9)
//       fit: {condition_number, residual_rms, residual_variance, noise_floor,
//             free_run_rms, free_run_rms_mm, noise_floor_mm, nrmse_fit_percent, window,
//             segments: {length, total, used, skipped_uninformative, skipped_by_cap,
//                        seconds_*, min_information, max_segments, information_used}}
//                       (output error: the shooting segments used, output_error.h)
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fhc/ident/fit.h"
#include "fhc/model/rig.h"

namespace fhc::ident {

struct PlantFile {
  std::string source_session;
  std::string validation_session;
  std::string method;  ///< "oe" or "ee"
  /// "accepted", "rejected", or empty for a file written before the quality gate.
  std::string verdict;
  std::vector<std::string> reasons;  ///< why it was rejected (empty when accepted)
  std::vector<RobotFit> robots;      ///< the robots fitted (one or both)
};

/// Write atomically (temporary file + rename). kCantCreate when it cannot.
void WritePlantFile(const std::filesystem::path& path, const PlantFile& plant);

/// Read and validate. kNoInput when missing; kDataError naming the key for anything
/// malformed (missing parameter, non-finite value, wrong version).
PlantFile ReadPlantFile(const std::filesystem::path& path);

/// Throws fhc::Error(kDataError) naming the file and its reasons when `plant` is marked
/// rejected and `force` is false; the message names `force_option` as the override.
void RequireAcceptedPlant(const PlantFile& plant, const std::filesystem::path& path, bool force,
                          const std::string& force_option = "--force");

/// The fitted rig model of robot `robot` (0 or 1) for simulation on `rig`: throws
/// kDataError when the file has no fit for that robot or when its structure does not match
/// the rig's (different gear ratio, resistance, inductance, voltage limit: it was fitted on
/// another robot or config).
model::RobotModel LoadPlantModel(const std::filesystem::path& path, const model::RigParams& rig,
                                 int robot);

/// Both robots (both must be in the file).
std::array<model::RobotModel, 2> LoadPlantModels(const std::filesystem::path& path,
                                                 const model::RigParams& rig);

}  // namespace fhc::ident
