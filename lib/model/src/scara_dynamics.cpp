#include "fhc/model/scara_dynamics.h"

namespace fhc::model {

ScaraInertia BaseParameters(const LinkInertial& link1, const LinkInertial& link2, double l1,
                            double jr1, double jr2) {
  ScaraInertia p;
  p.p1 = link1.mass * link1.com * link1.com + link1.inertia + link2.mass * l1 * l1;
  p.p2 = link2.mass * link2.com * link2.com + link2.inertia;
  p.p3 = link2.mass * l1 * link2.com;
  p.jr1 = jr1;
  p.jr2 = jr2;
  return p;
}

}  // namespace fhc::model
