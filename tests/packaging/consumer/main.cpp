// One step of the paper's fuzzy hysteresis coordinator through the installed fhc::coord.
// Exit 0 when the step is right, 1 otherwise.
#include <cmath>
#include <cstdio>

#include "fhc/coord/coordinator.h"

int main() {
  const fhc::coord::CoordinatorParams<double> params;  // ε = 3 mm, h = 0.5, δ = 0.5 mm, ...
  fhc::coord::Coordinator coordinator(fhc::coord::ParseCoordinatorType("fuzzy"), params);

  // x axis: robot 1 is 5 mm ahead of its taught position, robot 2 on it, so
  // e_A = e1 - e2 = 5 mm > ε. Fully "e_A is P, e1 is P, e2 is Z": Table 2, row 2 fires alone
  // ("R1 is N and R2 is Z"), Table 1's row alike: robot 1 is pulled back, robot 2 left alone.
  const Eigen::Vector2d x1d(0.30, 0.10), x2d(0.25, 0.20);
  const Eigen::Vector2d x1 = x1d + Eigen::Vector2d(5e-3, 0.0);
  const Eigen::Vector2d x2 = x2d;
  const fhc::coord::CoordinatorOutput out = coordinator.Step(x1, x2, x1d, x2d);

  std::printf("e_A = (%g, %g) m, engaged = (%d, %d), R1 = (%g, %g) m, R2 = (%g, %g) m\n",
              out.e_a.x(), out.e_a.y(), out.engaged[0], out.engaged[1], out.r1.x(), out.r1.y(),
              out.r2.x(), out.r2.y());
  // A fully fired N defuzzifies to its peak -R_max (exact COA of a symmetric triangle); 1 %
  // of R_max covers rounding while still telling an engaged output from a partial one.
  const double tolerance = 0.01 * params.r_max;
  const bool ok = out.engaged[0] && !out.engaged[1] &&
                  std::abs(out.r1.x() + params.r_max) < tolerance &&
                  std::abs(out.r2.x()) < tolerance && out.r1.y() == 0.0 && out.r2.y() == 0.0;
  if (!ok) {
    std::fprintf(stderr, "fhc_consumer: expected engaged x with R1 = -R_max = %g m, R2 = 0\n",
                 -params.r_max);
    return 1;
  }
  return 0;
}
