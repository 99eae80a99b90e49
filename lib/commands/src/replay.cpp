// fhc-replay: the option table, the parsing of ε lists and ranges, and the dispatch to
// replay::RunSweep (lib/replay does the work).
#include <atomic>
#include <csignal>
#include <list>
#include <map>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>

#include "common.h"
#include "fhc/cli/progress.h"
#include "fhc/commands/commands.h"
#include "fhc/core/cpus.h"
#include "fhc/experiment/manifest.h"
#include "fhc/replay/fitted_plant.h"
#include "fhc/replay/sweep.h"

namespace fhc::commands {
namespace {

// SIGINT/SIGTERM during a sweep: the handler only stores the signal (async-signal-safe); the
// sweep starts no new run, finishes those in flight and writes the summary of the runs done.
std::atomic<int> g_stop_signal{0};
extern "C" void OnReplayStopSignal(int sig) { g_stop_signal.store(sig); }

class StopSignalScope {
 public:
  StopSignalScope() {
    g_stop_signal.store(0);
    struct sigaction sa {};
    sa.sa_handler = OnReplayStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignalScope() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignalScope(const StopSignalScope&) = delete;
  StopSignalScope& operator=(const StopSignalScope&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

}  // namespace

using replay::kReplayTool;

const cli::OptionTable& ReplayOptions() {
  static const cli::OptionSpec kOptions[] = {
      {"epsilon", 'E', cli::Arg::kRequired, "LIST",
       "tolerances ε to replay, comma separated; bare numbers in mm (e.g. 1,2,3 or 2mm,0.003m)"},
      {"epsilon-range", 0, cli::Arg::kRequired, "A:S:B",
       "tolerances from A to B (inclusive) in steps of S, mm (e.g. 0.5:0.5:6)"},
      {"mode", 'm', cli::Arg::kRequired, "MODE",
       "signal: the logged errors through the coordinator (what it would have commanded);\n"
       "closed: the whole loop re-run on the session's simulated rig (how errors evolve)",
       "signal"},
      {"coordinator", 'c', cli::Arg::kRequired, "LIST",
       "coordinators to sweep: none, crisp, fuzzy, predictive, comma separated",
       "the session's own"},
      {"set",
       's',
       cli::Arg::kRequired,
       "KEY=VALUE",
       "override a value of the sessions' config (as fhc-capture's --set), e.g.\n"
       "control.coordinator.release_ratio=0.3",
       {},
       true},
      {"plant", 'p', cli::Arg::kRequired, "FILE",
       "closed mode: run the robots on their models fitted by fhc-fit (plant.yaml) instead "
       "of the session's simulated truth"},
      {"load", 0, cli::Arg::kRequired, "SOURCE",
       "with --plant, what loads the robots: arm (the config's arm model and load events), "
       "estimated (the joint torque each robot felt, estimated from the log and the fitted "
       "model, replayed with the arm detached), auto (arm for sim sessions, estimated for "
       "sessions recorded on the rig)",
       "auto"},
      {"manifest", 0, cli::Arg::kRequired, "FILE",
       "the sessions from a cohort manifest (CSV: session, subject, plant, tags; paths relative "
       "to the file) instead of SESSION...: each row's subject goes into its summary rows, and "
       "closed mode runs each session on its row's plant"},
      {"out", 'o', cli::Arg::kRequired, "DIR",
       "output directory: one session per run + summary.csv"},
      {"jobs", 'j', cli::Arg::kRequired, "N", "parallel runs",
       "the CPUs this process may use (its affinity mask, e.g. taskset; at most "
       "SLURM_CPUS_PER_TASK, else SLURM_CPUS_ON_NODE, when set)"},
      {"keep", 0, cli::Arg::kRequired, "WHAT",
       "what each run directory keeps besides its session.yaml: samples (its samples.csv), "
       "summary (none: the run's summary row only, and no samples are written at all), failed "
       "(samples.csv only of runs that are not complete)",
       "samples"},
      {"compress", 0, cli::Arg::kNone, "",
       "store each kept samples file gzip-compressed (samples.csv.gz)"},
      {"allow-unfinished", 0, cli::Arg::kNone, "",
       "replay sessions whose recorder never closed them (status recording)"},
      {"resume", 0, cli::Arg::kNone, "",
       "keep the run directories in DIR that a sweep with the same sessions, options and ε "
       "completed, compute the others, and rewrite summary.csv from all runs"},
      {"shard", 0, cli::Arg::kRequired, "K/N",
       "compute only shard K of N of the run list: run k (0-based, in summary order: session, "
       "coordinator, ε as given) is in shard (k mod N) + 1; DIR gets shard.yaml for 'merge'"},
      {"force", 'f', cli::Arg::kNone, "",
       "replace an existing summary.csv and run directories; use a --plant that fhc-fit marked "
       "rejected"},
  };
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      std::string(kReplayTool),
      "SESSION... (--epsilon LIST | --epsilon-range A:S:B) --out DIR [options]\n"
      "       fhc-replay merge SHARD_DIR... --out DIR [--force]",
      "Replay recorded sessions through the coordinator with other tolerances ε (and "
      "optionally other coordinators). Each run is written as a session directory under "
      "DIR, and DIR/summary.csv gets one row per run: RMS and max tracking error per robot "
      "and axis, max |e_A|, the fraction of time with |e_A| > ε, the engaged fraction, the "
      "switch count and the RMS compensation. A readable table goes to stdout.\n\n"
      "fhc-replay merge SHARD_DIR... --out DIR combines the summaries of the shards of one "
      "sweep (--shard K/N, same sessions and options) into DIR/summary.csv, equal to the "
      "summary of the unsharded sweep; the run directories stay in their shard directories. "
      "Shards of different sweeps, a run in two shards and a run in none are refused (65).",
      kOptions,
      "Exit codes: 0 ok, 64 usage (bad option or ε), 65 bad data (corrupt, incompatible or "
      "unfinished session), 66 session missing, 73 output exists or cannot be created, 74 "
      "I/O error, 78 invalid config value, 130 stopped by SIGINT/SIGTERM (summary.csv lists "
      "the runs done; --resume completes the sweep)."));
  return table;
}

namespace {

// The sweep the options ask for, but its plant (read by the caller, which owns it).
replay::ReplayRequest RequestFrom(const cli::ParsedArgs& args) {
  using replay::ReplayMode;
  replay::ReplayRequest request;
  for (const std::string& p : args.positionals()) request.sessions.emplace_back(p);
  if (args.Has("manifest") && !request.sessions.empty()) {
    throw cli::UsageError("give SESSION... or --manifest FILE, not both");
  }
  if (request.sessions.empty() && !args.Has("manifest")) {
    throw cli::UsageError("no SESSION given");
  }
  const auto list = args.Get("epsilon");
  const auto range = args.Get("epsilon-range");
  if (list && range) throw cli::UsageError("give --epsilon or --epsilon-range, not both");
  if (!list && !range) throw cli::UsageError("--epsilon LIST or --epsilon-range A:S:B is required");
  request.epsilons = list ? replay::ParseEpsilonList(*list, "epsilon")
                          : replay::ParseEpsilonRange(*range, "epsilon-range");
  const std::string mode = args.GetOr("mode", "signal");
  const auto parsed_mode = config::ParseEnum<ReplayMode>(mode);
  if (!parsed_mode) throw cli::UsageError("--mode: '" + mode + "' is not signal or closed");
  request.mode = *parsed_mode;
  if (const auto c = args.Get("coordinator")) {
    for (const std::string& name : cli::SplitList(*c, "coordinator")) {
      const auto type = config::ParseEnum<coord::CoordinatorType>(name);
      if (!type) {
        throw cli::UsageError("--coordinator: '" + name +
                              "' is not one of none, crisp, fuzzy, predictive");
      }
      request.coordinators.push_back(*type);
    }
  }
  request.overrides = args.GetAll("set");
  const auto out_dir = args.Get("out");
  if (!out_dir || out_dir->empty()) throw cli::UsageError("--out DIR is required");
  request.out = *out_dir;
  if (const auto jobs = args.GetInt("jobs")) {
    if (*jobs < 1 || *jobs > 1024) throw cli::UsageError("--jobs: must be in [1, 1024]");
    request.jobs = static_cast<unsigned>(*jobs);
  } else {
    request.jobs = UsableCpus();
  }
  request.allow_unfinished = args.Has("allow-unfinished");
  const std::string keep = args.GetOr("keep", "samples");
  const auto parsed_keep = config::ParseEnum<replay::KeepSamples>(keep);
  if (!parsed_keep) {
    throw cli::UsageError("--keep: '" + keep + "' is not one of samples, summary, failed");
  }
  request.keep = *parsed_keep;
  request.compress = args.Has("compress");
  request.force = args.Has("force");
  request.resume = args.Has("resume");
  if (const auto shard = args.Get("shard")) request.shard = replay::ParseShard(*shard);
  return request;
}

}  // namespace

namespace {

// fhc-replay merge SHARD_DIR... --out DIR
ExitCode RunMerge(const cli::ParsedArgs& args, const cli::OptionTable& table, std::ostream& err) {
  detail::RefuseOptions(args, table, {"out", "force"}, "merge");
  const std::vector<std::string>& positionals = args.positionals();
  if (positionals.size() < 2) throw cli::UsageError("merge needs at least one SHARD_DIR");
  const auto out_dir = args.Get("out");
  if (!out_dir || out_dir->empty()) throw cli::UsageError("merge needs --out DIR");
  std::vector<std::filesystem::path> shards(positionals.begin() + 1, positionals.end());
  const replay::MergeResult merged = replay::MergeShards(shards, *out_dir, args.Has("force"));
  if (!args.quiet()) {
    err << kReplayTool << ": merged " << merged.runs << " runs of " << merged.shards
        << " shards into " << merged.summary_csv.string() << '\n';
  }
  return ExitCode::kOk;
}

}  // namespace

// The fitted plants the request runs on: --plant for every session, or each manifest row's.
// The plants live in `fitted` (one per file), which the caller keeps for the sweep.
void ReadPlants(const cli::ParsedArgs& args, const std::vector<experiment::ManifestEntry>& rows,
                replay::ReplayRequest& request, std::list<replay::FittedPlant>& fitted) {
  using replay::LoadSource;
  const auto plant = args.Get("plant");
  bool listed = false;
  for (const auto& row : rows) listed = listed || !row.plant.empty();
  const bool closed = request.mode == replay::ReplayMode::kClosed;
  if (plant && !closed) {
    throw cli::UsageError("--plant needs --mode closed (signal mode runs no plant)");
  }
  if (plant && listed) throw cli::UsageError("give --plant or a manifest's plant column, not both");
  if (args.Has("load") && !plant && !(listed && closed)) {
    throw cli::UsageError("--load needs --plant (it chooses the fitted plant's load)");
  }
  if (!closed || (!plant && !listed)) return;
  const std::string load = args.GetOr("load", "auto");
  const auto source = config::ParseEnum<LoadSource>(load);
  if (!source) throw cli::UsageError("--load: '" + load + "' is not one of auto, arm, estimated");
  if (plant) {
    request.plant = &fitted.emplace_back(*plant, *source, args.Has("force"));
    return;
  }
  std::map<std::filesystem::path, const replay::FittedPlant*> by_file;
  for (const auto& row : rows) {
    const replay::FittedPlant* p = nullptr;
    if (!row.plant.empty()) {
      auto [it, fresh] = by_file.emplace(row.plant, nullptr);
      if (fresh) it->second = &fitted.emplace_back(row.plant, *source, args.Has("force"));
      p = it->second;
    }
    request.plants.push_back(p);
  }
}

ExitCode RunReplay(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = ReplayOptions();
  const std::optional<cli::ParsedArgs> parsed = detail::ParseOrAnswer(table, argc, argv, out);
  if (!parsed) return ExitCode::kOk;
  const cli::ParsedArgs& args = *parsed;
  if (!args.positionals().empty() && args.positionals().front() == "merge") {
    detail::Verbose verbose(table, args, err);
    return verbose.Step("merge", [&] { return RunMerge(args, table, err); });
  }
  using replay::LoadSource;
  using replay::ReplayMode;
  replay::ReplayRequest request = RequestFrom(args);
  detail::Verbose verbose(table, args, err);
  std::vector<experiment::ManifestEntry> rows;
  if (const auto manifest = args.Get("manifest")) {
    rows = experiment::ReadManifest(*manifest);
    for (const auto& row : rows) {
      request.sessions.push_back(row.session);
      request.subjects.push_back(row.subject);
    }
  }
  std::list<replay::FittedPlant> fitted;
  verbose.Step("read plant", [&] { ReadPlants(args, rows, request, fitted); });
  if (verbose.enabled()) {
    std::ostringstream eps;
    for (double e : request.epsilons) eps << (eps.tellp() > 0 ? ", " : "") << e * 1e3;
    verbose.Input("ε [mm]", eps.str());
    verbose.Input("jobs", std::to_string(request.jobs));
    verbose.Input("runs", std::to_string(request.sessions.size() *
                                         std::max<std::size_t>(1, request.coordinators.size()) *
                                         request.epsilons.size()));
  }

  const bool quiet = args.quiet();
  cli::ProgressBar bar("replay", 1000,
                       quiet ? cli::ProgressBar::Mode::kSilent : cli::ProgressBar::Mode::kAuto);
  replay::ReplayHooks hooks;
  hooks.note = [&](std::string_view text) {
    if (!quiet) err << kReplayTool << ": warning: " << text << '\n';
  };
  hooks.progress = [&](std::uint64_t done, std::uint64_t total) {
    bar.Update(total > 0 ? 1000 * done / total : 0);
  };
  const StopSignalScope signals;
  request.stop = &g_stop_signal;
  const replay::ReplayResult result =
      verbose.Step("sweep", [&] { return replay::RunSweep(request, hooks); });
  bar.Finish();
  if (!quiet) out << replay::SummaryTable(result);
  if (!quiet) {
    err << kReplayTool << ": " << result.computed << " runs computed, " << result.resumed
        << " kept from an earlier sweep, of " << result.planned;
    if (request.shard.Sharded()) {
      err << " (shard " << request.shard.index << " of " << request.shard.count << ", "
          << result.listed << " runs in all)";
    }
    err << "; wrote " << result.summary_csv.string() << '\n';
  }
  if (result.interrupted) {
    err << kReplayTool << ": stopped by signal " << g_stop_signal.load() << ": "
        << result.runs.size() << " of " << result.planned
        << " runs done; run the same command with --resume to complete the sweep\n";
    return ExitCode::kInterrupted;
  }
  return ExitCode::kOk;
}

}  // namespace fhc::commands
