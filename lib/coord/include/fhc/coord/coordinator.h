// The two-axis coordinator used by the control loop: one independent per-axis coordinator
// (switch + error mapping) for x and for y of the table frame, selectable none | crisp |
// fuzzy (the paper's) | predictive (fhc's, predictive_coordinator.h). Step is noexcept and
// allocation-free.
//
// Per axis (eqs. 1, 5, 6): e_i = x_i - x_i^d, A = x1 - x2, A_o = x1^d - x2^d, e_A = A - A_o.
// R_i is added to robot i's reference: x_ref,i = x_i^d + R_i.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string_view>

#include "fhc/coord/axis_output.h"
#include "fhc/coord/crisp_coordinator.h"
#include "fhc/coord/fuzzy_coordinator.h"
#include "fhc/coord/params.h"
#include "fhc/coord/predictive_coordinator.h"

namespace fhc::coord {

enum class CoordinatorType { kNone, kCrisp, kFuzzy, kPredictive };

/// "none" | "crisp" | "fuzzy" | "predictive"; throws fhc::Error(kConfig) listing the choices
/// otherwise.
CoordinatorType ParseCoordinatorType(std::string_view name);
std::string_view CoordinatorTypeName(CoordinatorType type);

struct CoordinatorOutput {
  Eigen::Vector2d r1 = Eigen::Vector2d::Zero();   ///< added to robot 1's reference (m)
  Eigen::Vector2d r2 = Eigen::Vector2d::Zero();   ///< added to robot 2's reference (m)
  Eigen::Vector2d e_a = Eigen::Vector2d::Zero();  ///< connection-vector error (m)
  std::array<bool, 2> engaged{};                  ///< switch state per axis (x, y)
};

class Coordinator {
 public:
  /// Throws fhc::Error(kConfig) on bad parameters (also for kNone: a config stays valid
  /// when the type is switched). kPredictive needs the loop's timing (the period and the
  /// robots' IMC λ): without it (the two-argument form) it is refused with kConfig.
  Coordinator(CoordinatorType type, const CoordinatorParams<double>& params,
              const LoopTiming& timing = {});

  /// Positions of both cuffs and their taught positions, table frame, metres.
  CoordinatorOutput Step(const Eigen::Vector2d& x1, const Eigen::Vector2d& x2,
                         const Eigen::Vector2d& x1d, const Eigen::Vector2d& x2d) noexcept;
  /// One axis from logged errors (signal replay): e_A, e1, e2 of that axis.
  AxisOutput<double> StepAxis(int axis, double e_a, double e1, double e2) noexcept;
  /// Both switches back to disengaged.
  void Reset() noexcept;

  CoordinatorType type() const noexcept { return type_; }
  const CoordinatorParams<double>& params() const noexcept { return params_; }
  const FuzzyCoordinator<double>& fuzzy(int axis) const noexcept { return fuzzy_[axis]; }
  const CrispCoordinator<double>& crisp(int axis) const noexcept { return crisp_[axis]; }
  /// The predictive axis coordinator; only for type() == kPredictive.
  const PredictiveCoordinator& predictive(int axis) const noexcept {
    return *predictive_[static_cast<std::size_t>(axis)];
  }

 private:
  CoordinatorType type_;
  CoordinatorParams<double> params_;
  std::array<CrispCoordinator<double>, 2> crisp_;
  std::array<FuzzyCoordinator<double>, 2> fuzzy_;
  std::array<std::optional<PredictiveCoordinator>, 2> predictive_;
};

}  // namespace fhc::coord
