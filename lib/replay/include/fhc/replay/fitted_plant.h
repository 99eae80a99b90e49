// Closed-mode replay on a plant identified by fhc-fit (`fhc-replay --mode closed
// --plant plant.yaml`): the rig of the session's own config (geometry, sensors, exercise,
// noise seed) with each robot's dynamics replaced by its fitted model
// (model::RigParams::model_override). What loads the robots is one of:
//   arm        the config's arm model and load events (a sim session: the same arm the
//              robots held when it was recorded);
//   estimated  the external joint torque each robot felt, estimated from the log and the
//              fitted model (ident::EstimateLoadTorque), replayed as an exogenous load
//              with the arm model detached. A session without simulated truth (recorded on
//              the real rig) has no arm model to trust, so this is its default.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>

#include "fhc/replay/closed_replay.h"

namespace fhc::replay {

enum class LoadSource { kAuto, kArm, kEstimated };
constexpr auto EnumNames(LoadSource) {
  return std::array{std::pair{std::string_view("auto"), LoadSource::kAuto},
                    std::pair{std::string_view("arm"), LoadSource::kArm},
                    std::pair{std::string_view("estimated"), LoadSource::kEstimated}};
}

class FittedPlant final : public PlantSource {
 public:
  /// Reads and validates the file now: kNoInput when missing, kDataError when malformed.
  /// kAuto: kArm for sessions with simulated truth, kEstimated for the others. A plant that
  /// fhc-fit marked rejected is refused (kDataError, with its reasons) unless
  /// `accept_rejected` (fhc-replay --force).
  explicit FittedPlant(std::filesystem::path plant_file, LoadSource load = LoadSource::kAuto,
                       bool accept_rejected = false);
  std::string Name() const override;
  /// Throws kDataError when the file lacks a robot or was fitted on another rig structure
  /// (gear ratio, resistance, voltage limit) than the session's config, or when the log
  /// cannot give a load estimate (too short, non-finite angles or commands).
  model::RigParams Rig(const experiment::SessionConfig& setup,
                       const session::Session& session) const override;
  /// The load source `session` gets (kAuto resolved).
  LoadSource LoadFor(const session::Session& session) const;

 private:
  std::filesystem::path path_;
  LoadSource load_;
};

}  // namespace fhc::replay
