// Closed-mode replay on a plant identified by fhc-fit (issue 7: `fhc-replay --mode closed
// --plant plant.yaml`): the rig of the session's own config (geometry, sensors, arm,
// exercise load events, noise seed) with each robot's dynamics replaced by its fitted model
// (model::RigParams::model_override). The arm model is the config's: a fit of the detached
// robots says nothing about the patient, and no external load torque is estimated here.
#pragma once

#include <filesystem>
#include <string>

#include "fhc/replay/closed_replay.h"

namespace fhc::replay {

class FittedPlant final : public PlantSource {
 public:
  /// Reads and validates the file now: kNoInput when missing, kDataError when malformed.
  explicit FittedPlant(std::filesystem::path plant_file);
  std::string Name() const override { return "fitted plant " + path_.string(); }
  /// Throws kDataError when the file lacks a robot or was fitted on another rig structure
  /// (gear ratio, resistance, voltage limit) than the session's config.
  model::RigParams Rig(const SessionSetup& setup) const override;

 private:
  std::filesystem::path path_;
};

}  // namespace fhc::replay
