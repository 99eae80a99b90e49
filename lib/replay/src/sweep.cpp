#include "fhc/replay/sweep.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "fhc/coord/params.h"
#include "fhc/core/atomic_file.h"
#include "fhc/core/dir_lock.h"
#include "fhc/core/number_format.h"
#include "fhc/core/quantity.h"
#include "fhc/core/split.h"
#include "fhc/core/status.h"
#include "fhc/core/text.h"
#include "fhc/core/units.h"
#include "fhc/core/version.h"
#include "fhc/replay/signal_replay.h"
#include "fhc/rig/capture.h"
#include "fhc/session/metrics.h"
#include "fhc/session/summary_csv.h"
#include "fhc/session/writer.h"

namespace fhc::replay {
namespace fs = std::filesystem;
using session::ComputeMetrics;
using session::RunMetrics;

namespace {

// Progress units per run, so runs of any length advance the bar evenly within themselves.
constexpr std::uint64_t kRunUnits = 1000;

// A START:STEP:STOP part in millimetres: a bare number is mm, "2mm" and "0.002 m" too; it
// must be finite and > 0. Bare numbers are kept as typed (so a grid of decimal mm values
// lands on the same doubles as a list); others are converted and rounded to 1 pm.
double ParseMm(std::string_view text, std::string_view option) {
  const std::string what = "--" + std::string(option);
  double si = 0;
  const std::string error = ParseQuantity(text, "m", si, "mm");
  if (!error.empty()) throw Error(ExitCode::kUsage, what + ": " + error);
  double mm = std::round(si * 1e12) / 1e9;
  if (IsBareNumber(text)) {
    ParseNumberPrefix(TrimSpace(text), mm);
  }
  if (!std::isfinite(mm) || !(mm > 0)) {
    throw Error(ExitCode::kUsage, what + ": '" + std::string(text) + "' is not a positive length");
  }
  return mm;
}

// ε in metres, within the one range coord::CheckEpsilon states.
double EpsilonFromMm(double mm, std::string_view option) {
  const double epsilon = MmToM(mm);
  coord::CheckEpsilon(epsilon, "--" + std::string(option), ExitCode::kUsage);
  return epsilon;
}

// m → mm for names and tables, rounded to 1 pm so 2.5e-3 m prints as 2.5.
double MetresToMm(double m) { return std::round(m * 1e12) / 1e9; }

std::string SessionName(const fs::path& path) {
  fs::path p = path.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  std::string name = p.filename().string();
  return name.empty() || name == "." ? std::string("session") : name;
}

struct LoadedSession {
  fs::path path;
  std::string name;
  session::Session session;
  experiment::SessionConfig setup;
  std::vector<coord::CoordinatorType> coordinators;
};

struct RunPlan {
  std::size_t session = 0;
  coord::CoordinatorType coordinator = coord::CoordinatorType::kFuzzy;
  double epsilon = 0;
  fs::path dir;
};

YAML::Node Provenance(const LoadedSession& s, const RunPlan& run, ReplayMode mode,
                      const PlantSource* plant) {
  YAML::Node node(YAML::NodeType::Map);
  node["mode"] = std::string(config::EnumName(mode));
  node["source"] = fs::absolute(s.path).lexically_normal().string();
  node["source_tool"] = s.session.metadata.tool;
  node["source_start_time_utc"] = s.session.metadata.start_time_utc;
  node["epsilon"] = FormatYamlNumber(run.epsilon);
  node["coordinator"] = std::string(coord::CoordinatorTypeName(run.coordinator));
  if (plant != nullptr) node["plant"] = plant->Name();
  return node;
}

// The replayed session's summary: the run metrics (session.yaml keys) and the ε they used.
std::map<std::string, double> SummaryMap(const RunMetrics& m, double epsilon) {
  std::map<std::string, double> s;
  s["epsilon_m"] = epsilon;
  session::AddMetricsToSummary(m, s);
  return s;
}

// Signal mode: the counterfactual records written as a session beside the logged ones.
std::vector<session::TickRecord> RunSignal(const LoadedSession& s, const RunPlan& run, bool force,
                                           const YAML::Node& provenance) {
  coord::CoordinatorParams<double> params = s.setup.config.control.coordinator_params;
  params.epsilon = run.epsilon;
  std::vector<session::TickRecord> records =
      ReplaySignal(s.session.records, run.coordinator, params);

  session::SessionMetadata meta;
  meta.tool = std::string(kReplayTool);
  meta.backend = "replay";
  meta.rate_hz = s.session.metadata.rate_hz;
  meta.sim_truth = s.session.metadata.sim_truth;
  if (s.setup.has_config) {
    experiment::CaptureConfig config = s.setup.config;
    config.control.coordinator = run.coordinator;
    config.control.coordinator_params.epsilon = run.epsilon;
    meta.config = config::WriteConfig(config);
    if (!s.setup.capture_mode.empty()) meta.config["mode"] = s.setup.capture_mode;
  } else {
    meta.config = YAML::Node(YAML::NodeType::Map);
  }
  meta.config[experiment::kReplayConfigKey] = provenance;
  std::unique_ptr<session::SessionWriter> writer =
      session::SessionWriter::Open(run.dir, std::move(meta), force);
  for (const session::TickRecord& r : records) writer->PushWait(r);
  writer->Close(session::SessionStatus::kComplete, s.session.metadata.events,
                SummaryMap(ComputeMetrics(records, run.epsilon), run.epsilon));
  return records;
}

}  // namespace

std::vector<double> ParseEpsilonList(std::string_view text, std::string_view option) {
  std::vector<double> out;
  for (const std::string& piece : SplitList(text, option)) {
    out.push_back(coord::ParseEpsilon(piece, "--" + std::string(option)));
  }
  return out;
}

std::vector<double> ParseEpsilonRange(std::string_view text, std::string_view option) {
  std::vector<std::string_view> parts;
  std::size_t pos = 0;
  while (true) {
    const std::size_t colon = text.find(':', pos);
    parts.push_back(text.substr(pos, colon == text.npos ? text.npos : colon - pos));
    if (colon == text.npos) break;
    pos = colon + 1;
  }
  if (parts.size() != 3) {
    throw Error(ExitCode::kUsage, "--" + std::string(option) + ": '" + std::string(text) +
                                      "' is not START:STEP:STOP (bare numbers in mm)");
  }
  // The ends get ε's own check first (with its "did you mean" for a unit slip).
  coord::ParseEpsilon(parts[0], "--" + std::string(option));
  coord::ParseEpsilon(parts[2], "--" + std::string(option));
  const double start = ParseMm(parts[0], option);
  const double step = ParseMm(parts[1], option);
  const double stop = ParseMm(parts[2], option);
  if (stop < start) {
    throw Error(ExitCode::kUsage, "--" + std::string(option) + ": stop " + std::string(parts[2]) +
                                      " is below start " + std::string(parts[0]));
  }
  // Inclusive of stop when it lies on the grid up to a relative 1e-9 of a step, the
  // rounding error of (stop − start)/step for decimal inputs.
  const double count = std::floor((stop - start) / step + 1e-9) + 1;
  if (count > 10000) {
    throw Error(ExitCode::kUsage, "--" + std::string(option) + ": '" + std::string(text) +
                                      "' gives " + FormatShortest(count) +
                                      " values (at most 10000)");
  }
  std::vector<double> out;
  for (long i = 0; i < static_cast<long>(count); ++i) {
    const double mm = std::round((start + static_cast<double>(i) * step) * 1e9) / 1e9;
    out.push_back(EpsilonFromMm(mm, option));
  }
  return out;
}

std::string RunName(std::string_view session, coord::CoordinatorType type, double epsilon) {
  return std::string(session) + "-" + std::string(coord::CoordinatorTypeName(type)) + "-eps" +
         FormatShortest(MetresToMm(epsilon)) + "mm";
}

std::string SummaryCsv(const ReplayResult& result) {
  std::vector<session::SummaryRow> rows;
  for (const RunResult& r : result.runs) {
    session::SummaryRow& row = rows.emplace_back(session::SummaryRowOf(r.metrics));
    row.session = r.session;
    row.mode = std::string(config::EnumName(result.mode));
    row.coordinator = std::string(coord::CoordinatorTypeName(r.coordinator));
    row.epsilon_m = r.epsilon;
    row.run_dir = r.dir.filename().string();
    row.note = r.note;
  }
  return session::FormatSummaryCsv(rows);
}

std::string SummaryTable(const ReplayResult& result) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%-20s %-6s %7s | %7s %7s %7s %7s | %7s %6s %6s %5s %7s\n",
                "session", "coord", "eps mm", "e1x", "e1y", "e2x", "e2y", "max eA", "out%", "eng%",
                "sw", "rms R");
  out << line;
  std::snprintf(line, sizeof line, "%-20s %-6s %7s | %-31s | %7s %6s %6s %5s %7s\n", "", "", "",
                "RMS tracking error [mm]", "[mm]", "", "", "", "[mm]");
  out << line << std::string(104, '-') << '\n';
  for (const RunResult& r : result.runs) {
    const RunMetrics& m = r.metrics;
    std::string name = r.session.size() > 20 ? r.session.substr(0, 19) + "~" : r.session;
    std::snprintf(line, sizeof line,
                  "%-20s %-6s %7.3f | %7.3f %7.3f %7.3f %7.3f | %7.3f %6.1f %6.1f %5ld %7.3f%s%s\n",
                  name.c_str(), std::string(coord::CoordinatorTypeName(r.coordinator)).c_str(),
                  MetresToMm(r.epsilon), m.rms_e[0][0] * 1e3, m.rms_e[0][1] * 1e3,
                  m.rms_e[1][0] * 1e3, m.rms_e[1][1] * 1e3, m.max_e_a * 1e3, 100 * m.frac_outside,
                  100 * m.engaged_frac, m.switches, m.rms_r * 1e3, r.note.empty() ? "" : "  ",
                  r.note.c_str());
    out << line;
  }
  return out.str();
}

namespace {

// A notice: collected in the result and passed on as it arises.
void Note(ReplayResult& result, const ReplayHooks& hooks, const std::string& text) {
  result.notes.push_back(text);
  if (hooks.note) hooks.note(text);
}

void CheckRequest(const ReplayRequest& request) {
  if (request.sessions.empty()) throw Error(ExitCode::kUsage, "no session given");
  if (request.epsilons.empty())
    throw Error(ExitCode::kUsage, "no ε given (--epsilon or --epsilon-range)");
  if (request.out.empty()) throw Error(ExitCode::kUsage, "--out DIR is required");
  for (double e : request.epsilons) {
    if (!(e > 0) || !std::isfinite(e)) {
      throw Error(ExitCode::kUsage, "ε = " + FormatShortest(e) + " m: must be positive and finite");
    }
  }
}

// The sessions read and checked, with the coordinators each is to be replayed under.
std::vector<LoadedSession> LoadSessions(const ReplayRequest& request, ReplayResult& result,
                                        const ReplayHooks& hooks) {
  std::vector<LoadedSession> sessions;
  std::set<std::string> names;
  for (const fs::path& path : request.sessions) {
    LoadedSession s;
    s.path = path;
    s.name = SessionName(path);
    if (!names.insert(s.name).second) {
      throw Error(ExitCode::kUsage,
                  "two sessions are named '" + s.name + "': their runs would share directories");
    }
    s.session = session::ReadSession(path);
    if (s.session.unfinished()) {
      if (!request.allow_unfinished) {
        throw Error(ExitCode::kDataError,
                    path.string() +
                        ": unfinished session (status 'recording': the recorder "
                        "never closed it); replay it anyway with --allow-unfinished");
      }
      Note(result, hooks,
           path.string() + ": unfinished session, replaying its " +
               std::to_string(s.session.records.size()) + " samples up to the last flush");
    }
    if (s.session.cut_by_io_error() && !request.allow_unfinished) {
      throw Error(ExitCode::kDataError,
                  path.string() +
                      ": the recording was cut short by an I/O error (status 'io_error'); "
                      "replay what it holds anyway with --allow-unfinished");
    }
    for (const std::string& w : s.session.warnings) Note(result, hooks, path.string() + ": " + w);
    if (s.session.records.empty()) {
      throw Error(ExitCode::kDataError, path.string() + ": the session has no samples");
    }
    s.setup = experiment::ReadSessionConfig(s.session, request.overrides);
    s.coordinators = request.coordinators.empty()
                         ? std::vector<coord::CoordinatorType>{s.setup.config.control.coordinator}
                         : request.coordinators;
    sessions.push_back(std::move(s));
  }
  return sessions;
}

// Every session × coordinator × ε, in that order, each into its own run directory.
std::vector<RunPlan> PlanRuns(const ReplayRequest& request,
                              const std::vector<LoadedSession>& sessions) {
  std::vector<RunPlan> plans;
  for (std::size_t i = 0; i < sessions.size(); ++i) {
    for (coord::CoordinatorType type : sessions[i].coordinators) {
      for (double e : request.epsilons) {
        plans.push_back({i, type, e, request.out / RunName(sessions[i].name, type, e)});
      }
    }
  }
  return plans;
}

// The output directory exists and is locked for the sweep (a second sweep into it refuses),
// and nothing of the sweep is overwritten without --force.
DirectoryLock PrepareOutput(const ReplayRequest& request, const fs::path& summary_csv,
                            const std::vector<RunPlan>& plans) {
  std::error_code ec;
  fs::create_directories(request.out, ec);
  if (ec || !fs::is_directory(request.out)) {
    throw Error(ExitCode::kCantCreate, request.out.string() +
                                           ": cannot create the output directory" +
                                           (ec ? " (" + ec.message() + ")" : ""));
  }
  DirectoryLock lock(request.out);
  if (!request.force) {
    if (fs::exists(summary_csv)) {
      throw Error(ExitCode::kCantCreate,
                  summary_csv.string() + " exists (use --force to replace the sweep)");
    }
    for (const RunPlan& p : plans) {
      if (fs::exists(p.dir)) {
        throw Error(ExitCode::kCantCreate, p.dir.string() + " exists (use --force)");
      }
    }
  }
  return lock;
}

// One run of the plan into r; its progress goes to units, each step announced on changed.
void ExecuteRun(const RunPlan& p, const LoadedSession& s, const ReplayRequest& request,
                const PlantSource* plant, RunResult& r, std::atomic<std::uint64_t>& units,
                std::condition_variable& changed) {
  r.session = s.name;
  r.epsilon = p.epsilon;
  r.coordinator = p.coordinator;
  r.dir = p.dir;
  const YAML::Node provenance = Provenance(s, p, request.mode, plant);
  if (request.mode == ReplayMode::kSignal) {
    r.metrics = ComputeMetrics(RunSignal(s, p, request.force, provenance), p.epsilon);
  } else {
    const ClosedRun run =
        ReplayClosed(s.session, s.setup, p.coordinator, p.epsilon, *plant, p.dir, request.force,
                     provenance, [&](long done, long total) {
                       units.store(total > 0 ? kRunUnits * static_cast<std::uint64_t>(done) /
                                                   static_cast<std::uint64_t>(total)
                                             : 0);
                       changed.notify_one();
                     });
    r.metrics = ComputeMetrics(run.records, p.epsilon);
    r.note = run.note;
  }
}

// Runs the plans in parallel into result.runs (one per plan, same order), reporting progress
// from the calling thread; the first failed run's error is rethrown once all workers stopped.
void ExecuteRuns(const ReplayRequest& request, const ReplayHooks& hooks,
                 const std::vector<LoadedSession>& sessions, const std::vector<RunPlan>& plans,
                 const PlantSource* plant, ReplayResult& result) {
  // The pool: workers take runs by index; each run builds its own coordinator or loop and
  // plant, so no mutable state is shared beyond the counters below.
  const std::size_t n = plans.size();
  result.runs.resize(n);
  std::vector<std::exception_ptr> errors(n);
  std::vector<std::atomic<std::uint64_t>> units(n);
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> finished{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::condition_variable changed;
  auto work = [&] {
    while (!failed.load()) {
      const std::size_t k = next.fetch_add(1);
      if (k >= n) break;
      const RunPlan& p = plans[k];
      const LoadedSession& s = sessions[p.session];
      try {
        ExecuteRun(p, s, request, plant, result.runs[k], units[k], changed);
      } catch (...) {
        errors[k] = std::current_exception();
        failed.store(true);
      }
      units[k].store(kRunUnits);
      finished.fetch_add(1);
      changed.notify_one();
    }
  };
  unsigned jobs =
      request.jobs > 0 ? request.jobs : std::max(1u, std::thread::hardware_concurrency());
  jobs = static_cast<unsigned>(std::min<std::size_t>(jobs, n));
  std::vector<std::thread> pool;
  for (unsigned j = 0; j < jobs; ++j) pool.emplace_back(work);
  {
    std::unique_lock<std::mutex> lock(mutex);
    const std::uint64_t total = kRunUnits * n;
    while (finished.load() < n && !failed.load()) {
      changed.wait_for(lock, std::chrono::milliseconds(100));
      if (hooks.progress) {
        std::uint64_t done = 0;
        for (const auto& u : units) done += u.load();
        hooks.progress(done, total);
      }
    }
  }
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

// The summary goes to a temporary file renamed into place, so it is whole or absent
// (WriteFileAtomically: a symlink planted at either name is never written through).
void WriteSummary(const fs::path& summary_csv, const std::string& csv) {
  WriteFileAtomically(summary_csv, csv);
}

}  // namespace

ReplayResult RunSweep(const ReplayRequest& request, const ReplayHooks& hooks) {
  CheckRequest(request);
  ReplayResult result;
  result.mode = request.mode;

  // Load and check everything before any output exists.
  const std::vector<LoadedSession> sessions = LoadSessions(request, result, hooks);
  const SessionTruthPlant truth;
  const PlantSource* plant =
      request.mode == ReplayMode::kClosed ? (request.plant ? request.plant : &truth) : nullptr;

  const std::vector<RunPlan> plans = PlanRuns(request, sessions);
  result.summary_csv = request.out / "summary.csv";
  const DirectoryLock lock = PrepareOutput(request, result.summary_csv, plans);

  ExecuteRuns(request, hooks, sessions, plans, plant, result);
  for (const RunResult& r : result.runs) {
    if (!r.note.empty()) Note(result, hooks, r.dir.filename().string() + ": " + r.note);
  }

  WriteSummary(result.summary_csv, SummaryCsv(result));
  return result;
}

}  // namespace fhc::replay
