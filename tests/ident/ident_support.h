// Shared by the identification tests: truths drawn around the default rig and fhc-fit's
// command line on a vector of arguments.
#pragma once

#include <algorithm>
#include <cstdint>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "fhc/commands/commands.h"
#include "fhc/core/status.h"
#include "fhc/model/rig.h"

namespace fhc::ident::test_support {

/// Every robot parameter drawn independently within ±40 % of the default rig's (the same
/// draws for the same seed); the link-2 centre of mass kept on the link, efficiency ≤ 0.95.
inline model::RigParams DrawRig(std::uint64_t seed) {
  model::RigParams rig = model::DefaultRigParams();
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> factor(0.6, 1.4);
  for (auto& robot : rig.robot) {
    for (int j = 0; j < 2; ++j) {
      robot.link[j].mass *= factor(gen);
      robot.link[j].com *= factor(gen);
      robot.link[j].inertia *= factor(gen);
      robot.rotor_inertia[j] *= factor(gen);
      robot.friction[j].viscous *= factor(gen);
      robot.friction[j].coulomb *= factor(gen);
      robot.friction[j].stribeck_peak = robot.friction[j].coulomb;
      robot.drive[j].torque_constant *= factor(gen);
      robot.drive[j].amplifier_gain *= factor(gen);
      robot.drive[j].efficiency = std::min(0.95, robot.drive[j].efficiency * factor(gen));
    }
    robot.link[1].com = std::min(robot.link[1].com, robot.geometry.l2);
  }
  rig.seed = seed;
  return rig;
}

/// fhc-fit's command line (lib/commands) on `args` (args[0] is the program name), output
/// on the terminal.
inline ExitCode RunFit(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return commands::RunFit(static_cast<int>(args.size()), argv.data(), std::cout, std::cerr);
}

}  // namespace fhc::ident::test_support
