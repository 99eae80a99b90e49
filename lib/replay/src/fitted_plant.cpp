#include "fhc/replay/fitted_plant.h"

#include <utility>

#include "fhc/config/binder.h"
#include "fhc/experiment/resolve.h"
#include "fhc/ident/data.h"
#include "fhc/ident/load_torque.h"
#include "fhc/ident/plant_file.h"

namespace fhc::replay {

FittedPlant::FittedPlant(std::filesystem::path plant_file, LoadSource load, bool accept_rejected)
    : path_(std::move(plant_file)), load_(load) {
  ident::RequireAcceptedPlant(ident::ReadPlantFile(path_), path_, accept_rejected);
}

std::string FittedPlant::Name() const {
  std::string name = "fitted plant " + path_.string();
  if (load_ != LoadSource::kAuto) {
    name += " (load: " + std::string(config::EnumName(load_)) + ")";
  }
  return name;
}

LoadSource FittedPlant::LoadFor(const session::Session& session) const {
  if (load_ != LoadSource::kAuto) return load_;
  return session.metadata.sim_truth ? LoadSource::kArm : LoadSource::kEstimated;
}

model::RigParams FittedPlant::Rig(const experiment::SessionConfig& setup,
                                  const session::Session& session) const {
  model::RigParams rig = experiment::SimRigFor(setup.config);
  const std::array<model::RobotModel, 2> models = ident::LoadPlantModels(path_, rig);
  for (int r = 0; r < model::kNumRobots; ++r) rig.model_override[r] = models[r];
  if (LoadFor(session) == LoadSource::kEstimated) {
    rig.arm_attached = false;
    rig.load_events.clear();
    for (int r = 0; r < model::kNumRobots; ++r) {
      const ident::RobotSeries series = ident::ToDaqVolts(
          ident::ExtractRobotSeries(session.records, r, /*with_truth=*/false), rig.robot[r]);
      rig.joint_torque_profile[r] = ident::EstimateLoadTorque(series, models[r]);
    }
  }
  return rig;
}

}  // namespace fhc::replay
