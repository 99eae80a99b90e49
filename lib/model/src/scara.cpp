#include "fhc/model/scara.h"

#include <cmath>

#include "fhc/core/units.h"

namespace fhc::model {

bool WithinJointLimits(const ScaraGeometry& g, const Vector2& q) noexcept {
  return (q.array() >= g.q_min.array()).all() && (q.array() <= g.q_max.array()).all();
}

IkResult InverseKinematics(const ScaraGeometry& g, const Vector2& x, Elbow elbow) noexcept {
  IkResult result;
  const double dx = x(0) - g.base.x;
  const double dy = x(1) - g.base.y;
  const double ct = std::cos(g.base.theta);
  const double st = std::sin(g.base.theta);
  // Target in base coordinates (rotate by −θ).
  const double px = ct * dx + st * dy;
  const double py = -st * dx + ct * dy;
  const double r2 = px * px + py * py;
  const double cos_q2 = (r2 - g.l1 * g.l1 - g.l2 * g.l2) / (2.0 * g.l1 * g.l2);
  // The negated comparison also refuses a NaN target.
  if (!(cos_q2 >= -1.0 && cos_q2 <= 1.0)) {
    result.status = IkStatus::kOutOfReach;
    return result;
  }
  const double q2_abs = std::acos(cos_q2);
  const double q2 = elbow == Elbow::kPositive ? q2_abs : -q2_abs;
  double q1 = std::atan2(py, px) - std::atan2(g.l2 * std::sin(q2), g.l1 + g.l2 * cos_q2);
  if (q1 > kPi) q1 -= 2.0 * kPi;
  if (q1 <= -kPi) q1 += 2.0 * kPi;
  const Vector2 q(q1, q2);
  if (!WithinJointLimits(g, q)) {
    result.status = IkStatus::kOutsideJointLimits;
    return result;
  }
  result.status = IkStatus::kOk;
  result.q = q;
  return result;
}

}  // namespace fhc::model
