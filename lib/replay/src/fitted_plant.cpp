#include "fhc/replay/fitted_plant.h"

#include <utility>

#include "fhc/ident/plant_file.h"
#include "fhc/rig/config.h"

namespace fhc::replay {

FittedPlant::FittedPlant(std::filesystem::path plant_file) : path_(std::move(plant_file)) {
  (void)ident::ReadPlantFile(path_);
}

model::RigParams FittedPlant::Rig(const SessionSetup& setup) const {
  model::RigParams rig = rig::SimRigFor(setup.config);
  const std::array<model::RobotModel, 2> models = ident::LoadPlantModels(path_, rig);
  for (int r = 0; r < model::kNumRobots; ++r) rig.model_override[r] = models[r];
  return rig;
}

}  // namespace fhc::replay
