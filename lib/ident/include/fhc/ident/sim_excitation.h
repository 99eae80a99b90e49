// A simulated identification run, recorded exactly as a capture session records it: the
// rig plant with the arm detached, each joint following its multi-sine reference under a
// joint PD with back-EMF feedforward, rows of session::TickRecord (angles from the ADC
// counts through the nominal calibration, commanded volts, true angles). Tests and the
// benchmark use it as their excitation session until fhc-capture records real ones; it is
// also the oracle that shows what the excitation yields on the default rig.
#pragma once

#include <array>
#include <vector>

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

}  // namespace fhc::ident
