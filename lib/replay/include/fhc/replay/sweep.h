// ε sweeps (DESIGN §9): every session × coordinator × ε combination replayed in
// signal or closed mode, in parallel, each run written as a session-format directory
// under the output directory, plus one summary.csv with a row per run.
//
//   OUT/summary.csv
//   OUT/<session>-<coordinator>-eps<ε in mm>mm/{session.yaml,summary.csv,samples.csv}
//
// A run is computed in OUT/.partial-<run> and renamed to its name when it is complete, so a
// run directory is whole or absent; its own summary.csv holds its row. --resume keeps the
// run directories of an earlier sweep with the same provenance and computes the rest.
//
// Runs are independent: each job owns its coordinator (signal) or its loop and plant
// (closed); the loaded sessions are shared read-only. Results do not depend on --jobs.
#pragma once

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/coord/coordinator.h"
#include "fhc/replay/closed_replay.h"
#include "fhc/replay/shard.h"
#include "fhc/session/metrics.h"

namespace fhc::replay {

/// The tool named in the metadata of the sessions a sweep writes.
inline constexpr std::string_view kReplayTool = "fhc-replay";

enum class ReplayMode { kSignal, kClosed };
constexpr auto EnumNames(ReplayMode) {
  return std::array{std::pair{std::string_view("signal"), ReplayMode::kSignal},
                    std::pair{std::string_view("closed"), ReplayMode::kClosed}};
}

/// What a run directory keeps besides its session.yaml (--keep).
enum class KeepSamples {
  kSamples,  ///< every run's samples.csv
  kSummary,  ///< none: the session.yaml and the run's summary row only
  kFailed,   ///< samples.csv only of runs that are not complete (run or replayed session)
};
constexpr auto EnumNames(KeepSamples) {
  return std::array{std::pair{std::string_view("samples"), KeepSamples::kSamples},
                    std::pair{std::string_view("summary"), KeepSamples::kSummary},
                    std::pair{std::string_view("failed"), KeepSamples::kFailed}};
}

struct ReplayRequest {
  std::vector<std::filesystem::path> sessions;
  std::vector<double> epsilons;  ///< [m], each > 0
  ReplayMode mode = ReplayMode::kSignal;
  /// Coordinators to sweep; empty: each session's own (its config's control.coordinator).
  std::vector<coord::CoordinatorType> coordinators;
  /// key.path=value applied to each session's config before the substitution.
  std::vector<std::string> overrides;
  std::filesystem::path out;
  unsigned jobs = 0;  ///< 0: fhc::UsableCpus() (affinity mask, Slurm allocation)
  bool allow_unfinished = false;
  bool force = false;
  KeepSamples keep = KeepSamples::kSamples;
  /// Store each kept samples file as samples.csv.gz (session::CompressSamples).
  bool compress = false;
  /// Keep the run directories that are complete and were made by this same request (their
  /// recorded provenance matches), compute the others, rewrite summary.csv from all.
  bool resume = false;
  /// Set (nonzero) from a signal handler: start no new run; runs in flight finish, and the
  /// summary lists the runs done (ReplayResult::interrupted).
  const std::atomic<int>* stop = nullptr;
  /// Closed mode's plant; nullptr: each session's own simulated truth.
  const PlantSource* plant = nullptr;
  /// Per session (a manifest's rows; shorter or empty: none): its subject id, carried into
  /// its rows (a session recorded with another id: kDataError), and its closed-mode plant
  /// (nullptr: `plant`).
  std::vector<std::string> subjects;
  std::vector<const PlantSource*> plants;
  /// Signal mode: a session of at most this many rows is kept in memory from the check that
  /// reads it first (27 MB at the default); a longer one is streamed from disk again by
  /// each pass of runs, so memory does not grow with it. 0 streams every session.
  std::size_t signal_hold_rows = 65536;
  /// Compute only this shard of the run list (ShardSpec's rule) and write OUT/shard.yaml
  /// for MergeShards; not sharded: every run, no shard.yaml.
  ShardSpec shard;
};

/// One run of the sweep.
struct RunResult {
  std::string session;  ///< the session's id (SessionIds: its name, made unique)
  double epsilon = 0;   ///< [m]
  coord::CoordinatorType coordinator = coord::CoordinatorType::kFuzzy;
  std::filesystem::path dir;  ///< where the run was written
  session::RunMetrics metrics;
  std::string note;  ///< e.g. a safety stop in closed mode
  /// How the run ended (summary.csv's status): complete | safety_stop | interrupted.
  std::string status = "complete";
  std::string cause;             ///< why it is not complete (the safety trip), else ""
  std::filesystem::path source;  ///< the replayed session, absolute
  /// The replayed session's own status: complete | safety_stop | interrupted | unfinished.
  std::string source_status;
  std::string subject_id, subject_group;  ///< the session's subject (config subject.id/group)
  /// The run's summary.csv row as written (also OUT/<run>/summary.csv after its header).
  std::string summary_line;
  bool resumed = false;  ///< kept from an earlier sweep (--resume), not computed now
};

struct ReplayResult {
  ReplayMode mode = ReplayMode::kSignal;
  std::vector<RunResult> runs;  ///< session-major, then coordinator, then ε (request order)
  std::size_t planned = 0;      ///< runs the request asked for (of its shard)
  std::size_t listed = 0;       ///< runs of the full list (all shards)
  std::size_t resumed = 0;      ///< of them, kept from an earlier sweep
  std::size_t computed = 0;     ///< of them, computed now
  /// Stopped by request.stop: runs holds only the runs done (resumed + computed < planned).
  bool interrupted = false;
  std::filesystem::path summary_csv;
  /// Things the user must know: unfinished sessions replayed, dropped partial rows.
  std::vector<std::string> notes;
};

struct ReplayHooks {
  /// Notices as they arise (also collected in ReplayResult::notes).
  std::function<void(std::string_view)> note;
  /// Work done of total (ticks over all runs), from the calling thread.
  std::function<void(std::uint64_t done, std::uint64_t total)> progress;
};

/// Load and check every session (kNoInput missing, kDataError corrupt/incompatible, and
/// kDataError for an unfinished one unless allow_unfinished), run the sweep with
/// request.jobs threads, write the runs and summary.csv. An existing summary.csv or run
/// directory is refused (kCantCreate) unless force.
ReplayResult RunSweep(const ReplayRequest& request, const ReplayHooks& hooks = {});

/// "1,2.5mm,0.003 m" → metres: bare numbers in mm, units as config values take them. Each
/// value must lie in ε's plausible range (coord::kEpsilonQuantity); else fhc::Error(kUsage)
/// naming `option`, the value and, for a bare number in the wrong unit, "did you mean".
std::vector<double> ParseEpsilonList(std::string_view text, std::string_view option);
/// "start:step:stop" (bare numbers in mm, or with units) → start, start + step, ... up to stop
/// inclusive (a stop within 1e-9 of a step counts as reached). Values rounded to 1 pm so 0.1-steps
/// print as typed.
std::vector<double> ParseEpsilonRange(std::string_view text, std::string_view option);

/// Each session's id in run names and summary rows: its directory name, or where sessions
/// share one, as many parent directories joined by "_" as tell them apart (p01/day1 and
/// p02/day1 → p01_day1, p02_day1). Deterministic for a given list. The same session given
/// twice: fhc::Error(kUsage).
std::vector<std::string> SessionIds(const std::vector<std::filesystem::path>& sessions);

/// The run directory name: "<session id>-<coordinator>-eps<mm>mm".
std::string RunName(std::string_view session, coord::CoordinatorType type, double epsilon);

/// summary.csv (session::FormatSummaryCsv): header and one row per run (lengths in mm,
/// fractions in [0, 1]).
std::string SummaryCsv(const ReplayResult& result);
/// A fixed-width table of the same numbers for stdout.
std::string SummaryTable(const ReplayResult& result);

}  // namespace fhc::replay
