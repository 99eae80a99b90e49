#include "fhc/coord/coordinator.h"

#include <string>

#include "fhc/core/status.h"

namespace fhc::coord {

CoordinatorType ParseCoordinatorType(std::string_view name) {
  if (name == "none") return CoordinatorType::kNone;
  if (name == "crisp") return CoordinatorType::kCrisp;
  if (name == "fuzzy") return CoordinatorType::kFuzzy;
  if (name == "predictive") return CoordinatorType::kPredictive;
  throw Error(ExitCode::kConfig, "coordinator type '" + std::string(name) +
                                     "' is not one of none, crisp, fuzzy, predictive");
}

std::string_view CoordinatorTypeName(CoordinatorType type) {
  switch (type) {
    case CoordinatorType::kNone:
      return "none";
    case CoordinatorType::kCrisp:
      return "crisp";
    case CoordinatorType::kFuzzy:
      return "fuzzy";
    case CoordinatorType::kPredictive:
      return "predictive";
  }
  return "unknown";
}

Coordinator::Coordinator(CoordinatorType type, const CoordinatorParams<double>& params,
                         const LoopTiming& timing)
    : type_(type),
      params_(params),
      crisp_{CrispCoordinator<double>(params), CrispCoordinator<double>(params)},
      fuzzy_{FuzzyCoordinator<double>(params), FuzzyCoordinator<double>(params)} {
  Validate(params.predictive);
  if (type == CoordinatorType::kPredictive) {
    for (auto& p : predictive_) p.emplace(params, timing);
  }
}

AxisOutput<double> Coordinator::StepAxis(int axis, double e_a, double e1, double e2) noexcept {
  switch (type_) {
    case CoordinatorType::kCrisp:
      return crisp_[axis].Step(e_a, e1, e2);
    case CoordinatorType::kFuzzy:
      return fuzzy_[axis].Step(e_a, e1, e2);
    case CoordinatorType::kPredictive:
      return predictive_[static_cast<std::size_t>(axis)]->Step(e_a, e1, e2);
    case CoordinatorType::kNone:
      break;
  }
  return {};
}

CoordinatorOutput Coordinator::Step(const Eigen::Vector2d& x1, const Eigen::Vector2d& x2,
                                    const Eigen::Vector2d& x1d,
                                    const Eigen::Vector2d& x2d) noexcept {
  CoordinatorOutput out;
  const Eigen::Vector2d e1 = x1 - x1d;  // eq. 1
  const Eigen::Vector2d e2 = x2 - x2d;
  out.e_a = (x1 - x2) - (x1d - x2d);  // eqs. 5–6: A - A_o
  for (int axis = 0; axis < 2; ++axis) {
    const AxisOutput<double> r = StepAxis(axis, out.e_a[axis], e1[axis], e2[axis]);
    out.r1[axis] = r.r1;
    out.r2[axis] = r.r2;
    out.engaged[axis] = r.engaged;
  }
  return out;
}

void Coordinator::Reset() noexcept {
  for (auto& c : crisp_) c.Reset();
  for (auto& c : fuzzy_) c.Reset();
  for (auto& c : predictive_) {
    if (c) c->Reset();
  }
}

}  // namespace fhc::coord
