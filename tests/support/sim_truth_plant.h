// The plant.yaml a perfect fhc-fit would write for the simulated rig: both robots with the
// default rig's own dynamics (method oe, no verdict). Tests write it as it is, or change it
// (scaled inertias, another gear ratio, a verdict) into the wrong plants they need.
#pragma once

#include <cstddef>

#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/model/rig.h"

namespace fhc::testing {

inline ident::PlantFile SimTruthPlant() {
  const model::RigParams rig = model::DefaultRigParams();
  ident::PlantFile plant;
  plant.method = "oe";
  for (int r = 0; r < 2; ++r) {
    ident::RobotFit fit;
    fit.robot = r;
    fit.estimate = ident::ParamsOf(model::MakeRobotModel(rig.robot[static_cast<std::size_t>(r)]));
    fit.structure = ident::StructureOf(rig.robot[static_cast<std::size_t>(r)]);
    plant.robots.push_back(fit);
  }
  return plant;
}

}  // namespace fhc::testing
