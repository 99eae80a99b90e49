// The claim runs shared by the claim-table tests (issue 20): the three shipped exercises as in
// README "The paper's claim on the simulated rig" (ε = 3 mm, +2 N·m elbow load at t = 10 s,
// window 0.5 s before to 1.5 s after) and the ten variants every claim table reports, named
// exactly so (epsN = ε N mm, loadX = the load change's torque X N·m, seedN = the sim's noise
// seed N); tune::ParseClaimScenario turns a name into its scenario.
#pragma once

#include <array>
#include <string_view>

namespace fhc::claim {

inline constexpr std::array<std::string_view, 13> kClaimRunNames = {
    "elbow_flexion",         "shoulder_sweep",        "combined_reach",
    "elbow_flexion/eps2",    "elbow_flexion/eps4",    "elbow_flexion/load-2",
    "elbow_flexion/load3.5", "shoulder_sweep/eps2",   "shoulder_sweep/load3.5",
    "combined_reach/eps4",   "combined_reach/load-2", "elbow_flexion/seed2",
    "shoulder_sweep/seed3",
};

}  // namespace fhc::claim
