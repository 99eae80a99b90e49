// Figure sets: the figures fhc-plot writes, assembled from sessions (DESIGN §8), replay
// sweep summaries and the configured coordinator (DESIGN §9).
//
// Every set is a list of named figures plus warnings for the reader. Sets validate their
// inputs loudly (fhc::Error with an ExitCode) where a figure would mislead — two sessions
// of different exercises or rates compared as "without vs with" — and warn where a figure
// is merely poorer (no load event, an unfinished session, differing durations). Empty or
// NaN-only series are left to the renderer, which draws "no data".
//
// Reading the resolved config of a session. session.yaml stores the config the run used,
// but its layout belongs to the capture tool; these functions look for what they need by
// shape, so they keep working when sections move:
//   - the coordinator section is the first mapping (depth first, document order) that has a
//     numeric key `epsilon` and sits under a key whose name contains "coord"; its type is
//     its `type` key or, failing that, a scalar `coordinator` key beside it;
//   - load changes are every element of any `load_events` sequence (key `time` or `t`, s),
//     merged with the session's events of kind "load_change";
//   - the exercise is the mapping under the first key `exercise`.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fhc/coord/params.h"
#include "fhc/plot/figure.h"
#include "fhc/session/session.h"

namespace fhc::plot {

/// One figure to be written as `stem`.png / `stem`.svg.
struct NamedFigure {
  std::string stem;
  Figure figure;
};

struct FigureSet {
  std::vector<NamedFigure> figures;
  std::vector<std::string> warnings;  ///< for the reader; the library never prints
};

// ---- What the resolved config says.

/// The coordinator section found by shape (see the file comment), or an undefined node.
YAML::Node FindCoordinatorSection(const YAML::Node& config);
/// ε (m) of the coordinator section, if any.
std::optional<double> ConfigEpsilon(const YAML::Node& config);
/// "none" | "crisp" | "fuzzy" as the config states it, or empty.
std::string ConfigCoordinatorType(const YAML::Node& config);
/// Coordinator parameters: CoordinatorParams defaults overridden by the keys the section has
/// (epsilon, release_ratio, zero_band, error_slope, band_slope, r_max, output_width; SI, or a
/// number with a unit such as "3 mm"), validated (fhc::Error kConfig naming `source`, the
/// key and the value). No section: the defaults, and *found = false.
coord::CoordinatorParams<double> ConfigCoordinatorParams(const YAML::Node& config,
                                                         const std::string& source,
                                                         bool* found = nullptr);

/// Load-change instants (s) of a session: events of kind "load_change" and the load events
/// of its resolved config, sorted, duplicates within half a control period merged.
std::vector<double> LoadChangeTimes(const session::Session& s);

// ---- Figure sets.

struct PaperOptions {
  /// ε (m) for the ±ε band; empty = from the --with session's config.
  std::optional<double> epsilon_m;
  /// Turn exercise/load mismatches between the two sessions into warnings.
  bool allow_mismatch = false;
};

/// Figs. 8–15 (tracking error e_i = x_i − x_i^d, eq. 1, in mm vs s; robot 1 X, Y and robot 2
/// X, Y, each without and with coordination, every pair on a shared y scale), the overlay
/// of each pair, e_A (eq. 6) of both runs with the ±ε band, and R₁/R₂ with the engaged
/// intervals shaded. Errors: sessions at different rates (kDataError); different exercises
/// (config `exercise` sections or taught trajectories x^d that differ, or different load
/// changes) kDataError unless allow_mismatch; no ε anywhere (kDataError, asks for
/// --epsilon).
FigureSet PaperFigures(const session::Session& without, const session::Session& with,
                       const PaperOptions& options);

/// The standard set for one session: tracking errors, e_A with the ±ε band (no band, with a
/// warning, when no ε is known), R with engagement, joint angles vs their references,
/// drive voltages.
FigureSet SessionFigures(const session::Session& s, std::optional<double> epsilon_m);

/// Figs. 5–6 from the fuzzy coordinator these parameters build (coord::FuzzyCoordinator's
/// engines, so the curves are the sets the coordinator evaluates): inputs e_A and e_i, and
/// outputs R_i, for both switch states. Variables with identical sets (e₁ ≡ e₂, R₁ ≡ R₂)
/// share a panel. `source` names where the parameters came from (figure title).
FigureSet MembershipFigures(const coord::CoordinatorParams<double>& params,
                            const std::string& source);

/// One row of an ε sweep's summary.csv (fhc-replay), SI (fractions in [0, 1]).
struct SweepRow {
  double epsilon_m = 0;
  std::string coordinator;
  double rms[2][2] = {};  ///< [robot][axis] RMS tracking error (m)
  double max[2][2] = {};  ///< [robot][axis] max |tracking error| (m)
  double max_e_a = 0;     ///< max |e_A| (m)
  double frac_outside = 0;
  double engaged_frac = 0;
  double switches = 0;
  double rms_r = 0;  ///< RMS compensation (m)
};

/// Reads summary.csv by header name. Columns: epsilon_mm (or epsilon in m), coordinator,
/// rms_e{1,2}_{x,y}, max_e{1,2}_{x,y}, max_eA, rms_R (m, or mm with a "_mm" suffix),
/// frac_outside, engaged_frac (fractions), switches; other columns are ignored. Missing
/// file kNoInput; missing columns (all named), bad numbers (file:line, column) kDataError.
/// Empty cells and "nan" are NaN.
std::vector<SweepRow> ReadSweepCsv(const std::filesystem::path& file);

/// Metrics vs ε, one series per metric and coordinator: sweep_tracking (RMS and max
/// tracking errors) and sweep_coordination (max |e_A|, time fractions, switches, RMS R).
FigureSet SweepFigures(const std::vector<SweepRow>& rows, const std::string& source);

/// Measured vs simulated joint angles (both robots, both joints) and their difference, on
/// the samples the two sessions share (matched by tick). Different rates: kDataError.
FigureSet FitFigures(const session::Session& measured, const session::Session& simulated);

}  // namespace fhc::plot
