#include "fhc/ident/parameters.h"

namespace fhc::ident {

const std::array<ParamInfo, kNumParams>& ParamTable() {
  // Bounds are physical plausibility, wide enough for any lab SCARA of this size: they keep
  // the output-error search out of non-physical regions (negative inertia, η > 1) and flag
  // a parameter that ends on one (plant.yaml: at_bound).
  static const std::array<ParamInfo, kNumParams> table = {{
      {"P1", "kg*m^2", "p1 + Jr1: link-1 base inertia plus joint-1 reflected rotor", true, 1e-4,
       10},
      {"p2", "kg*m^2", "m2*lc2^2 + I2", true, 1e-5, 10},
      {"p3", "kg*m^2", "m2*l1*lc2 (inertial coupling)", true, -10, 10},
      {"Jr2", "kg*m^2", "joint-2 reflected rotor inertia Jm*N2^2", true, 0, 10},
      {"b1", "N*m*s/rad", "joint-1 viscous friction (joint side)", true, 0, 100},
      {"b2", "N*m*s/rad", "joint-2 viscous friction (joint side)", true, 0, 100},
      {"tc1", "N*m", "joint-1 Coulomb friction", true, 0, 100},
      {"tc2", "N*m", "joint-2 Coulomb friction", true, 0, 100},
      {"k1", "N*m/V", "joint-1 drive gain N*Kt*G/R (ideal stall torque per DAQ volt)", true, 1e-3,
       1e3},
      {"k2", "N*m/V", "joint-2 drive gain N*Kt*G/R", true, 1e-3, 1e3},
      {"e1", "V*s/rad", "joint-1 back-EMF in DAQ volts Kt*N/G", false, 1e-3, 1e3},
      {"e2", "V*s/rad", "joint-2 back-EMF in DAQ volts Kt*N/G", false, 1e-3, 1e3},
      {"eta1", "1", "joint-1 gear efficiency", false, 0.2, 1.0},
      {"eta2", "1", "joint-2 gear efficiency", false, 0.2, 1.0},
  }};
  return table;
}

int FindParam(std::string_view name) {
  const auto& table = ParamTable();
  for (int i = 0; i < kNumParams; ++i) {
    if (table[i].name == name) return i;
  }
  return -1;
}

RobotStructure StructureOf(const model::RobotParams& robot) {
  RobotStructure s;
  for (int j = 0; j < 2; ++j) {
    const model::Drive& d = robot.drive[j];
    s.gear_ratio[j] = d.gear_ratio;
    s.resistance[j] = d.resistance;
    s.inductance[j] = d.inductance;
    s.voltage_limit[j] = d.voltage_limit;
    s.current_smoothing[j] = d.current_smoothing;
    s.speed_smoothing[j] = d.speed_smoothing;
    s.friction_smoothing[j] = robot.friction[j].smoothing_speed;
  }
  return s;
}

ParamVector ParamsOf(const model::RobotModel& m) {
  ParamVector th{};
  th[kP1] = m.inertia.p1 + m.inertia.jr1;
  th[kP2] = m.inertia.p2;
  th[kP3] = m.inertia.p3;
  th[kJr2] = m.inertia.jr2;
  for (int j = 0; j < 2; ++j) {
    const model::Drive& d = m.drive[j];
    th[kViscous1 + j] = m.friction[j].viscous;
    th[kCoulomb1 + j] = m.friction[j].coulomb;
    th[kGain1 + j] = d.gear_ratio * d.torque_constant * d.amplifier_gain / d.resistance;
    th[kBackEmf1 + j] = d.torque_constant * d.gear_ratio / d.amplifier_gain;
    th[kEfficiency1 + j] = d.efficiency;
  }
  return th;
}

}  // namespace fhc::ident
