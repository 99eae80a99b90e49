// The claim runs of README "The paper's claim on the simulated rig", shared by the claim-table
// tests: an exercise on the default rig with its sudden load change, the shared variant list
// of the claim (ε, load torque, noise seed) and the statistics of the window around the load
// change (0.5 s before to 1.5 s after t = 10 s).
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/model/rig.h"
#include "fhc/rig/sim_run.h"

namespace fhc::rig::testing {

/// One claim case: an exercise with ε, the load change's torque and the noise seed.
struct ClaimCase {
  std::string name;          ///< "elbow_flexion" or a variant "elbow_flexion/eps2"
  std::string exercise;      ///< built-in exercise
  double epsilon = 3e-3;     ///< m
  double load_torque = 2.0;  ///< N·m of the load change (the exercises' own: 2)
  std::uint64_t seed = 1;    ///< the sim's noise seed (the default: 1)
};

/// The three shipped exercises as shipped (ε = 3 mm, +2 N·m at t = 10 s, seed 1).
std::vector<ClaimCase> ShippedClaimCases();
/// The ten held-out variants, each named as the claim table and the oracle name it.
std::vector<ClaimCase> VariantClaimCases();

/// Statistics over ticks [from, to): per robot i and axis a the RMS and peak of
/// e_i = x_i − x_d; max |e_A| (the measured e_A the coordinator sees); time with |e_A| > ε on
/// either axis; time engaged on either axis; and the switch changes (engaged flips, summed
/// over both axes).
struct ClaimStats {
  double rms[2][2] = {};
  double peak[2][2] = {};
  double max_ea = 0;        ///< m
  double time_outside = 0;  ///< s
  double engaged_time = 0;  ///< s
  int switch_changes = 0;
};
ClaimStats WindowStats(const std::vector<session::TickRecord>& records, long from, long to,
                       double ts, double epsilon);

/// An exercise on the default rig with the default controllers.
struct ExerciseRun {
  model::RigParams rig;
  experiment::Exercise exercise;
  control::Trajectory trajectory;
  experiment::ControlSetup setup;

  explicit ExerciseRun(const std::string& name, bool with_load_events = true);
  /// The exercise of a claim case: its load torque, seed and ε applied.
  explicit ExerciseRun(const ClaimCase& c);
  /// Repeat the exercise `reps` times with one controller (learning carries over).
  std::vector<SimRunResult> Repeat(int reps, long ticks = -1);
};

/// The window of the claim: 0.5 s before to 1.5 s after the load change at t = 10 s, as ticks
/// at 1 kHz, and the ticks a run needs to cover it.
inline constexpr long kClaimFrom = 9500;
inline constexpr long kClaimTo = 11500;

/// One claim case run with one coordinator (the default parameters but the case's ε, and the
/// predictive coordinator's `predictive`), its window's statistics.
ClaimStats RunClaim(const ClaimCase& c, coord::CoordinatorType type,
                    const coord::PredictiveParams& predictive = {});

}  // namespace fhc::rig::testing

// The names of the 13 claim runs in their order (oracle_test.cpp: tune::ParseClaimScenario
// turns a name into its scenario; ShippedClaimCases + VariantClaimCases above are the same runs).
namespace fhc::claim {

inline constexpr std::array<std::string_view, 13> kClaimRunNames = {
    "elbow_flexion",         "shoulder_sweep",        "combined_reach",
    "elbow_flexion/eps2",    "elbow_flexion/eps4",    "elbow_flexion/load-2",
    "elbow_flexion/load3.5", "shoulder_sweep/eps2",   "shoulder_sweep/load3.5",
    "combined_reach/eps4",   "combined_reach/load-2", "elbow_flexion/seed2",
    "shoulder_sweep/seed3",
};

}  // namespace fhc::claim
