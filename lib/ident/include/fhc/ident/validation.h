// Validation of an identified model on held-out data: the model is run free on
// the logged commands over consecutive windows of the held-out data, each window starting
// from the state that best explains its first 100 ms through the model (θ fixed, only the
// start state estimated, as simulation-error validation does), and compared with the
// measured angles:
//   free-run RMS [rad]  = RMS over windows, samples and joints of q_sim − q_meas
//   free-run RMS [mm]   = RMS of ‖FK(q_sim) − FK(q_meas)‖ at the cuff
//   noise floor [rad]   = σ_q of the sensors (what a perfect model would still show)
//   noise floor [mm]    = RMS of ‖J(q)·σ_q‖_F, the same noise seen at the cuff
//   NRMSE fit [%]       = 100·(1 − ‖q_sim − q_meas‖/‖q_meas − mean(q_meas)‖) per joint
// Windows (1 s by default) keep the comparison about the dynamics: a joint driven through
// its back-EMF integrates any tiny gain error into an unbounded drift over a long free run.
#pragma once

#include <array>
#include <vector>

#include "fhc/ident/data.h"
#include "fhc/ident/parameters.h"
#include "fhc/model/scara.h"

namespace fhc::ident {

struct ValidationReport {
  double window = 0.0;                         ///< [s] free-run window
  std::size_t samples = 0;                     ///< samples compared
  double free_run_rms = 0.0;                   ///< [rad]
  std::array<double, 2> free_run_rms_joint{};  ///< [rad]
  double free_run_rms_mm = 0.0;                ///< [mm] at the cuff
  double noise_floor = 0.0;                    ///< [rad]
  double noise_floor_mm = 0.0;                 ///< [mm]
  std::array<double, 2> nrmse_fit_percent{};
  /// free-run RMS over the noise floor (1 = as good as the sensor allows).
  double ratio() const { return noise_floor > 0.0 ? free_run_rms / noise_floor : 0.0; }
};

/// The windowed free run itself: the model's joint angles [rad] at samples
/// [0, floor(n/len)·len) of `data` (len = window/period), each window started from its
/// estimated state and driven by the logged commands (data.u in DAQ volts, ToDaqVolts).
/// Throws fhc::Error(kDataError) when `data` is shorter than one window.
std::vector<model::Vector2> FreeRun(const RobotSeries& data, const ParamVector& theta,
                                    const RobotStructure& structure, double noise_sigma,
                                    double window = 1.0, int substeps = 4);

/// Throws fhc::Error(kDataError) when `data` is shorter than one window.
ValidationReport Validate(const RobotSeries& data, const ParamVector& theta,
                          const RobotStructure& structure, const model::ScaraGeometry& geometry,
                          double noise_sigma, double window = 1.0, int substeps = 4);

}  // namespace fhc::ident
