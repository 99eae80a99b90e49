#include "fhc/model/arm.h"

#include <cmath>
#include <string>

#include "fhc/core/status.h"

namespace fhc::model {
namespace {

void RequirePositive(double value, const char* key) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw Error(ExitCode::kConfig,
                std::string("arm.") + key + " must be > 0, got " + std::to_string(value));
  }
}

void RequireNonNegative(double value, const std::string& key) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw Error(ExitCode::kConfig, "arm." + key + " must be >= 0, got " + std::to_string(value));
  }
}

}  // namespace

ArmLoad LoadAt(const ArmParams& arm, const std::vector<LoadEvent>& events, double t) {
  ArmLoad load = InitialLoad(arm);
  for (const LoadEvent& event : events) {
    if (event.time > t) break;
    ApplyLoadEvent(event, load);
  }
  return load;
}

void ValidateArm(const ArmParams& arm, const std::vector<LoadEvent>& events) {
  RequirePositive(arm.upper_arm_length, "upper_arm_length");
  RequirePositive(arm.forearm_length, "forearm_length");
  RequirePositive(arm.upper_arm.mass, "upper_arm.mass");
  RequirePositive(arm.forearm.mass, "forearm.mass");
  RequireNonNegative(arm.upper_arm.inertia, "upper_arm.inertia");
  RequireNonNegative(arm.forearm.inertia, "forearm.inertia");
  RequirePositive(arm.upper_arm_cuff, "upper_arm_cuff");
  RequirePositive(arm.forearm_cuff, "forearm_cuff");
  if (arm.upper_arm_cuff > arm.upper_arm_length) {
    throw Error(ExitCode::kConfig, "arm.upper_arm_cuff (" + std::to_string(arm.upper_arm_cuff) +
                                       " m) lies beyond the elbow (upper_arm_length " +
                                       std::to_string(arm.upper_arm_length) + " m)");
  }
  if (arm.forearm_cuff > arm.forearm_length) {
    throw Error(ExitCode::kConfig, "arm.forearm_cuff (" + std::to_string(arm.forearm_cuff) +
                                       " m) lies beyond the wrist (forearm_length " +
                                       std::to_string(arm.forearm_length) + " m)");
  }
  const char* joint_names[2] = {"shoulder", "elbow"};
  for (int i = 0; i < 2; ++i) {
    const char* cuff = i == kForearmCuff ? "forearm" : "upper_arm";
    RequireNonNegative(arm.tissue_stiffness[i], std::string("tissue_stiffness.") + cuff);
    RequireNonNegative(arm.tissue_damping[i], std::string("tissue_damping.") + cuff);
    RequireNonNegative(arm.joint_stiffness(i), std::string("joint_stiffness.") + joint_names[i]);
    RequireNonNegative(arm.joint_damping(i), std::string("joint_damping.") + joint_names[i]);
  }
  double previous = -INFINITY;
  for (std::size_t k = 0; k < events.size(); ++k) {
    const LoadEvent& e = events[k];
    const std::string where = "load_events[" + std::to_string(k) + "]";
    if (!std::isfinite(e.time) || !std::isfinite(e.value)) {
      throw Error(ExitCode::kConfig, where + ": time and value must be finite");
    }
    if (e.time < previous) {
      throw Error(ExitCode::kConfig, where + ".time " + std::to_string(e.time) +
                                         " s is earlier than the previous event's " +
                                         std::to_string(previous) + " s (sort the list)");
    }
    if (e.kind == LoadEventKind::kStiffness && e.value < 0.0) {
      throw Error(ExitCode::kConfig,
                  where + ".value: stiffness must be >= 0, got " + std::to_string(e.value));
    }
    previous = e.time;
  }
}

ScaraInertia ArmInertia(const ArmParams& arm) {
  return BaseParameters(arm.upper_arm, arm.forearm, arm.upper_arm_length, 0.0, 0.0);
}

}  // namespace fhc::model
