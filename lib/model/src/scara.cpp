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
  double st, ct;
  SinCos(g.base.theta, st, ct);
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
  // sin q2 = ±√((1 − c)(1 + c)), sign of q2 (q2_abs ∈ [0, π]); (1 − c)(1 + c) keeps its
  // relative accuracy near c = ±1, where 1 − c² would not.
  const double sin_q2_abs = std::sqrt((1.0 - cos_q2) * (1.0 + cos_q2));
  const double sin_q2 = elbow == Elbow::kPositive ? sin_q2_abs : -sin_q2_abs;
  // q1 = atan2(p) − atan2(b, a) with (a, b) = (l1 + l2·cos q2, l2·sin q2), as one atan2 of
  // the difference angle: atan2(py·a − px·b, px·a + py·b) (the rotation of p by −atan2(b, a),
  // scaled by |(a, b)|).
  const double a = g.l1 + g.l2 * cos_q2;
  const double b = g.l2 * sin_q2;
  double q1 = std::atan2(py * a - px * b, px * a + py * b);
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
