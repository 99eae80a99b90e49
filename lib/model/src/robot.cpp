#include "fhc/model/robot.h"

namespace fhc::model {

RobotModel MakeRobotModel(const RobotParams& robot) {
  RobotModel m;
  const double n1 = robot.drive[0].gear_ratio;
  const double n2 = robot.drive[1].gear_ratio;
  m.inertia = BaseParameters(robot.link[0], robot.link[1], robot.geometry.l1,
                             robot.rotor_inertia[0] * n1 * n1, robot.rotor_inertia[1] * n2 * n2);
  m.friction = robot.friction;
  m.drive = robot.drive;
  return m;
}

}  // namespace fhc::model
