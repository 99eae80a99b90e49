// What the controllers assume about the rig (their model, not the simulated truth): the
// control rate, each robot's nominal geometry, controller parameters and potentiometer
// calibration, and the coordinator (DESIGN §5–6). The control file (configs/control.yaml)
// binds to it; DefaultControlSetup derives the defaults that depend on the rig.
#pragma once

#include <array>

#include "fhc/config/field.h"
#include "fhc/control/robot_controller.h"
#include "fhc/control/schema.h"
#include "fhc/coord/coordinator.h"
#include "fhc/coord/params.h"
#include "fhc/coord/schema.h"
#include "fhc/model/rig.h"
#include "fhc/model/scara.h"
#include "fhc/model/schema.h"
#include "fhc/model/sensor.h"

namespace fhc::experiment {

/// Everything the controllers assume about the rig (their model, not the simulated truth).
struct ControlSetup {
  double rate_hz = 1000.0;
  std::array<model::ScaraGeometry, 2> geometry{};                     ///< [robot]
  std::array<control::RobotControllerParams, 2> controller{};         ///< [robot]
  std::array<std::array<model::AdcCalibration, 2>, 2> calibration{};  ///< [robot][joint]
  coord::CoordinatorType coordinator = coord::CoordinatorType::kFuzzy;
  coord::CoordinatorParams<double> coordinator_params{};
};

/// Controller assumptions matching a rig exactly (nominal geometry and calibration) with
/// the default controller tuning.
ControlSetup DefaultControlSetup(const model::RigParams& rig);

/// The loop timing the coordinator needs (the predictive one: its period and the robots'
/// IMC λ), from a setup; every place that builds a coordinator for a setup uses it.
inline coord::LoopTiming CoordinatorTimingFor(const ControlSetup& setup) {
  return {1.0 / setup.rate_hz, {setup.controller[0].imc.lambda, setup.controller[1].imc.lambda}};
}

/// The coordinator section: its type and parameters together (control.coordinator.type).
struct CoordinatorConfigView {
  coord::CoordinatorType& type;
  coord::CoordinatorParams<double>& params;
};
template <class V>
void Visit(V& v, CoordinatorConfigView& c) {
  v.Field("type", c.type, config::kOptional,
          "none: independent controllers; crisp: Table 1; fuzzy: Table 2 (paper §3–4); "
          "predictive: fhc's non-ringing coordinator (predictive_coordinator.h)");
  Visit(v, c.params);
}

/// The control file: both robot controllers and the coordinator. Robot-specific values
/// that DefaultControlSetup derives from the rig (geometry, calibration, elbow, the
/// feedforward centres, the voltage limit) keep their derived defaults unless stated.
template <class V>
void Visit(V& v, ControlSetup& s) {
  using config::kOptional;
  v.Section("robot1", s.controller[0], kOptional, "controller of robot 1 (forearm)");
  v.Section("robot2", s.controller[1], kOptional, "controller of robot 2 (upper arm)");
  CoordinatorConfigView coordinator{s.coordinator, s.coordinator_params};
  v.Section("coordinator", coordinator, kOptional, "the coordinator (paper §3–4, params.h)");
}

}  // namespace fhc::experiment
