// A simulated identification run, recorded exactly as a capture session records it: the
// rig plant with the arm detached, each joint following its multi-sine reference under a
// joint PD with back-EMF feedforward, rows of session::TickRecord (angles from the ADC
// counts through the nominal calibration, the motor-volt commands, true angles). The
// identification tests and benchmark use it as a fast excitation session without the capture
// loop (the pipeline test records one through fhc-capture, from WriteExcitationCsv); it is
// also the oracle that shows what the excitation yields on the default rig.
#pragma once

#include <array>
#include <filesystem>
#include <vector>

#include "fhc/control/trajectory.h"
#include "fhc/ident/excitation.h"
#include "fhc/model/rig.h"
#include "fhc/session/record.h"

namespace fhc::ident {

struct SimExcitationOptions {
  ExcitationOptions excitation;
  /// PD gains per joint: u = ê·q̇_ref + kp·(q_ref − q) + kd·(q̇_ref − q̇_est) [V/rad, V·s/rad],
  /// with ê the nominal back-EMF e = Kt·N/G of the rig config. The joints behave like
  /// velocity sources (q̇ ≈ u/e), so kp/e ≈ 10 rad/s is the tracking bandwidth.
  std::array<double, 2> kp{20.0, 10.0};
  std::array<double, 2> kd{0.3, 0.1};
  double command_limit = 10.0;  ///< [V] DAQ output range
};

/// The excitation of each robot, centred on its posture after plant.Reset().
std::array<Excitation, 2> DesignRigExcitation(const model::RigParams& rig,
                                              const ExcitationOptions& options);

/// Run the excitation on a RigPlant built from `rig` (arm_attached is forced to false) and
/// return one record per tick, with the true_ angle fields filled.
std::vector<session::TickRecord> RecordSimExcitation(model::RigParams rig,
                                                     const SimExcitationOptions& options);

/// Excitation options for a capture through fhc-capture's controllers (the cuff-space IMC
/// tracks the FK of the joint references): the speed caps leave room under the safety
/// supervisor's max_joint_speed (3 rad/s) for tracking overshoot, and the margin to the stops
/// is twice the supervisor's joint_margin (0.1 rad).
ExcitationOptions CaptureExcitationOptions();

/// The excitation as a taught cuff trajectory (capture's CSV, t, x1d, y1d, x2d, y2d in s and
/// m): x_i(t) = FK_i(q_i(t)) of each robot's multi-sine around its posture at the arm's rest
/// cuffs (DesignRigExcitation), sampled every `knot_interval` seconds. The capture's natural
/// cubic spline through 10 ms knots reproduces a 2 Hz harmonic to ~1e-7 m (error
/// ≈ h⁴·max|x⁗|/384), far below the potentiometers' 0.1 mm quantisation. Throws
/// fhc::Error(kConfig) for a bad interval or excitation, kCantCreate/kIoError for the file.
/// `header` replaces the default header (arm_attached: false); it must say arm_attached false.
void WriteExcitationCsv(const std::filesystem::path& path, const model::RigParams& rig,
                        const ExcitationOptions& options, double knot_interval = 0.01,
                        const control::CuffCsvAttributes& header = {});

}  // namespace fhc::ident
