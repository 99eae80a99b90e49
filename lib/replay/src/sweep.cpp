#include "fhc/replay/sweep.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <span>
#include <sstream>
#include <thread>

#include "fhc/coord/params.h"
#include "fhc/core/atomic_file.h"
#include "fhc/core/cpus.h"
#include "fhc/core/dir_lock.h"
#include "fhc/core/number_format.h"
#include "fhc/core/quantity.h"
#include "fhc/core/split.h"
#include "fhc/core/status.h"
#include "fhc/core/text.h"
#include "fhc/core/units.h"
#include "fhc/core/version.h"
#include "fhc/experiment/manifest.h"
#include "fhc/replay/signal_replay.h"
#include "fhc/rig/capture.h"
#include "fhc/session/compressed_samples.h"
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

// The directory names of a session's absolute path, outermost first.
std::vector<std::string> PathNames(const fs::path& path) {
  std::vector<std::string> names;
  for (const fs::path& part : fs::absolute(path).lexically_normal().relative_path()) {
    if (!part.empty() && part != ".") names.push_back(part.string());
  }
  if (names.empty()) names.push_back("session");
  return names;
}

}  // namespace

std::vector<std::string> SessionIds(const std::vector<fs::path>& sessions) {
  std::vector<std::vector<std::string>> names;
  for (const fs::path& p : sessions) names.push_back(PathNames(p));
  std::vector<std::size_t> depth(sessions.size(), 1);
  auto id = [&](std::size_t i) {
    std::string out;
    for (std::size_t k = names[i].size() - depth[i]; k < names[i].size(); ++k) {
      out += (out.empty() ? "" : "_") + names[i][k];
    }
    return out;
  };
  // Sessions sharing an id take one more parent directory each round, until all differ.
  for (;;) {
    std::map<std::string, std::vector<std::size_t>> by_id;
    for (std::size_t i = 0; i < sessions.size(); ++i) by_id[id(i)].push_back(i);
    bool grew = false;
    for (const auto& [text, members] : by_id) {
      if (members.size() < 2) continue;
      bool group_grew = false;
      for (std::size_t i : members) {
        if (depth[i] < names[i].size()) {
          ++depth[i];
          group_grew = true;
        }
      }
      grew = grew || group_grew;
      if (!group_grew) {
        throw Error(ExitCode::kUsage, sessions[members[0]].string() + " and " +
                                          sessions[members[1]].string() +
                                          " are the same session (or their paths read the same "
                                          "as run names): give each once");
      }
    }
    if (!grew) break;
  }
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < sessions.size(); ++i) ids.push_back(id(i));
  return ids;
}

namespace {

// A session's status as summary.csv states it: "recording" after the run means the
// recorder never closed it, so the session is unfinished.
std::string SourceStatusName(session::SessionStatus status) {
  return status == session::SessionStatus::kRecording ? "unfinished"
                                                      : std::string(config::EnumName(status));
}

struct LoadedSession {
  fs::path path;
  std::string name;
  // Closed mode: the whole session. Signal mode: its metadata, warnings and dir, and its
  // records only when it is short (CheckSession): else the runs stream them from disk.
  session::Session session;
  std::size_t rows = 0;  // samples, counted (and every row checked) when it was loaded
  experiment::SessionConfig setup;
  std::vector<coord::CoordinatorType> coordinators;
  std::vector<std::string> overrides;
  const PlantSource* plant = nullptr;  // closed mode: this session's plant (else nullptr)
};

// Signal runs read the session in chunks of this many records (1.7 MB), two chunks at a
// time: the workers replay one while this thread parses the next.
constexpr std::size_t kChunkRecords = 4096;
// Runs fed from one pass over a session (each holds its coordinator, metrics and writer;
// with samples.csv also a 1 MiB row buffer and an open file, so fewer share a pass).
constexpr std::size_t kSignalGroupWithSamples = 16;
constexpr std::size_t kSignalGroupSummaryOnly = 64;

// The session as ReadSession reads it, every row parsed and checked: its metadata and
// warnings, and in *rows how many rows it holds; its records only when there are at most
// `hold` of them (ReplayRequest::signal_hold_rows; else none), so its runs need not parse
// it again.
session::Session CheckSession(const fs::path& path, std::size_t hold, std::size_t* rows) {
  session::SampleReader reader(path);
  session::Session out;
  std::unique_ptr<session::TickRecord[]> chunk(new session::TickRecord[kChunkRecords]);
  const std::size_t hold_rows = hold;
  bool keep = true;
  while (const std::size_t n = reader.Read({chunk.get(), kChunkRecords})) {
    keep = keep && out.records.size() + n <= hold_rows;
    if (keep) {
      out.records.insert(out.records.end(), chunk.get(), chunk.get() + n);
    } else if (!out.records.empty()) {
      std::vector<session::TickRecord>().swap(out.records);
    }
  }
  out.dir = path;
  out.truncated_last_row = reader.truncated_last_row();
  out.warnings = reader.warnings();
  out.metadata = reader.TakeMetadata();
  *rows = reader.rows();
  return out;
}

struct RunPlan {
  std::size_t session = 0;
  coord::CoordinatorType coordinator = coord::CoordinatorType::kFuzzy;
  double epsilon = 0;
  fs::path dir;
  fs::path partial;  // where the run is computed before it is renamed to dir
};

YAML::Node Provenance(const LoadedSession& s, const RunPlan& run, ReplayMode mode,
                      const PlantSource* plant, KeepSamples keep, bool compress) {
  YAML::Node node(YAML::NodeType::Map);
  node["mode"] = std::string(config::EnumName(mode));
  node["source"] = fs::absolute(s.path).lexically_normal().string();
  node["source_tool"] = s.session.metadata.tool;
  node["source_start_time_utc"] = s.session.metadata.start_time_utc;
  node["epsilon"] = FormatYamlNumber(run.epsilon);
  node["coordinator"] = std::string(coord::CoordinatorTypeName(run.coordinator));
  if (plant != nullptr) node["plant"] = plant->Name();
  node["keep"] = std::string(config::EnumName(keep));
  if (compress) node["compress"] = true;  // absent when false: runs made before it stay kept
  YAML::Node overrides(YAML::NodeType::Sequence);
  for (const std::string& o : s.overrides) overrides.push_back(o);
  node["overrides"] = overrides;
  return node;
}

// The replayed session's summary: the run metrics (session.yaml keys) and the ε they used.
std::map<std::string, double> SummaryMap(const RunMetrics& m, double epsilon) {
  std::map<std::string, double> s;
  s["epsilon_m"] = epsilon;
  session::AddMetricsToSummary(m, s);
  return s;
}

// Signal mode: one run's counterfactual records written as a session beside the logged
// ones, fed a chunk of logged records at a time (the session is streamed, not held), and
// the run's metrics. Without samples.csv the records go from the coordinator into the
// metrics and the writer's row count, none of them kept.
class SignalRun {
 public:
  SignalRun(const LoadedSession& s, const RunPlan& run, const YAML::Node& provenance,
            bool write_samples)
      : source_(s), epsilon_(run.epsilon), metrics_(run.epsilon) {
    coord::CoordinatorParams<double> params = s.setup.config.control.coordinator_params;
    params.epsilon = run.epsilon;
    // The predictive coordinator's timing: the logged rate and the session's IMC λ.
    coord::LoopTiming timing = experiment::CoordinatorTimingFor(s.setup.config.control);
    if (s.session.metadata.rate_hz > 0) timing.period = 1.0 / s.session.metadata.rate_hz;
    replayer_.emplace(run.coordinator, params, timing);  // bad parameters: before any output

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
    session::WriterOptions options;
    options.samples = write_samples;
    // The worker that feeds the run formats its rows: a writer thread (and its ring) per
    // run of a group would be many threads competing with the workers.
    options.writer_thread = false;
    // A summary-only run takes milliseconds in a partial directory that is removed if the
    // sweep dies: its only session.yaml is the final one.
    options.announce = write_samples;
    writer_ = session::SessionWriter::Open(run.partial, std::move(meta), /*force=*/true, options);
  }

  void Feed(std::span<const session::TickRecord> logged) {
    for (const session::TickRecord& in : logged) {
      const session::TickRecord r = replayer_->Step(in);
      metrics_.Add(r);
      writer_->PushWait(r);
    }
  }

  RunMetrics Close() {
    const RunMetrics result = metrics_.Result();
    writer_->Close(session::SessionStatus::kComplete, source_.session.metadata.events,
                   SummaryMap(result, epsilon_));
    writer_.reset();
    return result;
  }

 private:
  const LoadedSession& source_;
  double epsilon_;
  std::optional<SignalReplayer> replayer_;
  session::MetricsAccumulator metrics_;
  std::unique_ptr<session::SessionWriter> writer_;
};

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

namespace {

session::SummaryRow SummaryRowOfRun(const RunResult& r, ReplayMode mode) {
  session::SummaryRow row = session::SummaryRowOf(r.metrics);
  row.session = r.session;
  row.mode = std::string(config::EnumName(mode));
  row.coordinator = std::string(coord::CoordinatorTypeName(r.coordinator));
  row.epsilon_m = r.epsilon;
  row.run_dir = r.dir.filename().string();
  row.note = r.note;
  row.status = r.status;
  row.cause = r.cause;
  row.source = r.source.string();
  row.source_status = r.source_status;
  row.subject_id = r.subject_id;
  row.subject_group = r.subject_group;
  return row;
}

std::string SummaryHeader() { return session::FormatSummaryCsv({}); }

// The row as FormatSummaryCsv writes it, without the header.
std::string SummaryLine(const RunResult& r, ReplayMode mode) {
  const std::vector<session::SummaryRow> rows = {SummaryRowOfRun(r, mode)};
  return session::FormatSummaryCsv(rows).substr(SummaryHeader().size());
}

}  // namespace

std::string SummaryCsv(const ReplayResult& result) {
  std::string csv = SummaryHeader();
  for (const RunResult& r : result.runs) {
    csv += r.summary_line.empty() ? SummaryLine(r, result.mode) : r.summary_line;
  }
  return csv;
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
  if (request.force && request.resume) {
    throw Error(ExitCode::kUsage, "give --resume (keep the runs done) or --force (replace them)");
  }
  for (double e : request.epsilons) {
    if (!(e > 0) || !std::isfinite(e)) {
      throw Error(ExitCode::kUsage, "ε = " + FormatShortest(e) + " m: must be positive and finite");
    }
  }
}

// A subject the manifest names for session i: the session's own when it has none; a
// session recorded with another subject is a data error, not a row to mislabel.
void ApplyListedSubject(const ReplayRequest& request, std::size_t i, LoadedSession& s) {
  if (i >= request.subjects.size()) return;
  experiment::ApplyListedSubject(request.subjects[i], s.path, s.setup.config.subject.id);
}

// The sessions read and checked, with the coordinators each is to be replayed under.
std::vector<LoadedSession> LoadSessions(const ReplayRequest& request, ReplayResult& result,
                                        const ReplayHooks& hooks) {
  std::vector<LoadedSession> sessions;
  const std::vector<std::string> ids = SessionIds(request.sessions);
  for (std::size_t i = 0; i < request.sessions.size(); ++i) {
    const fs::path& path = request.sessions[i];
    LoadedSession s;
    s.path = path;
    s.name = ids[i];
    if (request.mode == ReplayMode::kSignal) {
      s.session = CheckSession(path, request.signal_hold_rows,
                               &s.rows);  // the runs stream the samples from disk
    } else {
      s.session = session::ReadSession(path);
      s.rows = s.session.records.size();
    }
    if (s.session.unfinished()) {
      if (!request.allow_unfinished) {
        throw Error(ExitCode::kDataError,
                    path.string() +
                        ": unfinished session (status 'recording': the recorder "
                        "never closed it); replay it anyway with --allow-unfinished");
      }
      Note(result, hooks,
           path.string() + ": unfinished session, replaying its " + std::to_string(s.rows) +
               " samples up to the last flush");
    }
    if (s.session.cut_by_io_error() && !request.allow_unfinished) {
      throw Error(ExitCode::kDataError,
                  path.string() +
                      ": the recording was cut short by an I/O error (status 'io_error'); "
                      "replay what it holds anyway with --allow-unfinished");
    }
    for (const std::string& w : s.session.warnings) Note(result, hooks, path.string() + ": " + w);
    if (s.rows == 0) {
      throw Error(ExitCode::kDataError, path.string() + ": the session has no samples");
    }
    s.setup = experiment::ReadSessionConfig(s.session, request.overrides);
    ApplyListedSubject(request, i, s);
    s.overrides = request.overrides;
    s.coordinators = request.coordinators.empty()
                         ? std::vector<coord::CoordinatorType>{s.setup.config.control.coordinator}
                         : request.coordinators;
    sessions.push_back(std::move(s));
  }
  return sessions;
}

// Every session × coordinator × ε, in that order, each into its own run directory (all
// shards: the caller keeps its shard's).
std::vector<RunPlan> PlanRuns(const ReplayRequest& request,
                              const std::vector<LoadedSession>& sessions) {
  std::vector<RunPlan> plans;
  for (std::size_t i = 0; i < sessions.size(); ++i) {
    for (coord::CoordinatorType type : sessions[i].coordinators) {
      for (double e : request.epsilons) {
        const std::string name = RunName(sessions[i].name, type, e);
        plans.push_back({i, type, e, request.out / name, request.out / (".partial-" + name)});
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
  if (!request.force && !request.resume) {
    if (fs::exists(summary_csv)) {
      throw Error(ExitCode::kCantCreate,
                  summary_csv.string() + " exists (use --force to replace the sweep)");
    }
    for (const RunPlan& p : plans) {
      if (fs::exists(p.dir)) {
        throw Error(ExitCode::kCantCreate,
                    p.dir.string() +
                        " exists (use --resume to keep the runs done, --force to "
                        "replace them)");
      }
    }
  }
  // A run directory may be replaced; anything else under its name is never deleted.
  for (const RunPlan& p : plans) {
    if (fs::exists(fs::symlink_status(p.dir, ec)) &&
        !(fs::is_directory(fs::symlink_status(p.dir, ec)) &&
          (fs::exists(p.dir / session::kSessionYaml, ec) || fs::is_empty(p.dir, ec)))) {
      throw Error(ExitCode::kCantCreate, p.dir.string() +
                                             " exists and is not a run directory (no "
                                             "session.yaml): not replacing it");
    }
  }
  return lock;
}

// What a run is (its identity in summary.csv), filled into r before it is computed.
void DescribeRun(const RunPlan& p, const LoadedSession& s, RunResult& r) {
  r.session = s.name;
  r.epsilon = p.epsilon;
  r.coordinator = p.coordinator;
  r.dir = p.dir;
  r.source = fs::absolute(s.path).lexically_normal();
  r.source_status = SourceStatusName(s.session.metadata.status);
  r.subject_id = s.setup.config.subject.id;
  r.subject_group = s.setup.config.subject.group;
}

// A partial directory left by a sweep that was killed is this sweep's to discard: its
// hidden name lives in an --out that this sweep holds locked (a symlink there: the link
// only goes).
void DiscardPartial(const RunPlan& p) {
  std::error_code ec;
  fs::remove_all(p.partial, ec);
  if (ec) {
    throw Error(ExitCode::kCantCreate,
                p.partial.string() + ": cannot remove the partial run: " + ec.message());
  }
}

// A closed run of the plan into r, in its partial directory, from its session's shared
// state; its progress goes to units (read by the progress loop at its own pace).
void ComputeClosedRun(const RunPlan& p, const LoadedSession& s, const ClosedSession& shared,
                      const ReplayRequest& request, const PlantSource* plant, RunResult& r,
                      std::atomic<std::uint64_t>& units) {
  const YAML::Node provenance =
      Provenance(s, p, request.mode, plant, request.keep, request.compress);
  const bool source_complete = r.source_status == "complete";
  const ClosedRun run = ReplayClosed(
      shared, p.coordinator, p.epsilon, p.partial, /*force=*/true, provenance,
      [&](long done, long total) {
        units.store(total > 0 ? kRunUnits * static_cast<std::uint64_t>(done) /
                                    static_cast<std::uint64_t>(total)
                              : 0,
                    std::memory_order_relaxed);
      },
      request.keep != KeepSamples::kSummary);
  r.metrics = run.metrics;
  r.note = run.note;
  r.status = std::string(config::EnumName(run.status));
  r.cause = run.cause;
  // --keep failed: whether a closed run completes is known only at its end.
  if (request.keep == KeepSamples::kFailed && source_complete &&
      run.status == session::SessionStatus::kComplete) {
    std::error_code ec;
    fs::remove(p.partial / session::kSamplesCsv, ec);
    if (ec) {
      throw Error(ExitCode::kIoError,
                  (p.partial / session::kSamplesCsv).string() + ": cannot remove: " + ec.message());
    }
  }
}

void WriteSummary(const fs::path& summary_csv, const std::string& csv);

// The finished run in its partial directory becomes the run directory (replacing one that
// PrepareOutput let go: --force, or --resume of a run made by another request).
void Publish(const fs::path& partial, const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dir, ec))) {
    fs::remove_all(dir, ec);
    if (ec) throw Error(ExitCode::kCantCreate, dir.string() + ": cannot replace: " + ec.message());
  }
  fs::rename(partial, dir, ec);
  if (ec) {
    throw Error(ExitCode::kIoError,
                partial.string() + ": cannot rename to " + dir.string() + ": " + ec.message());
  }
}

// The computed run's summary row written beside its session.yaml, then the run renamed into
// place: a run directory is whole or absent.
void PublishRun(const RunPlan& p, const ReplayRequest& request, RunResult& r) {
  if (request.compress) session::CompressSamples(p.partial);
  r.summary_line = SummaryLine(r, request.mode);
  WriteSummary(p.partial / "summary.csv", SummaryHeader() + r.summary_line);
  Publish(p.partial, p.dir);
}

// The state the closed runs of each session share (ClosedSession: the plant's rig, the
// trajectory and its checks, the desired joint motion), built by the first worker that
// needs it — the other waits for it rather than building it twice — and dropped when the
// session's last pending run is done, so a sweep over many sessions holds about one at a
// time. A build that throws leaves the slot empty: the run fails with that error (and the
// sweep stops), as it did when every run built its own.
class SharedSessions {
 public:
  SharedSessions(const std::vector<LoadedSession>& sessions, const std::vector<RunPlan>& plans,
                 const std::vector<char>& done)
      : sessions_(sessions), slots_(sessions.size()) {
    for (std::size_t k = 0; k < plans.size(); ++k) {
      if (!done[k]) ++slots_[plans[k].session].pending;
    }
  }

  std::shared_ptr<const ClosedSession> Acquire(std::size_t session) {
    Slot& slot = slots_[session];
    const std::lock_guard<std::mutex> lock(slot.mutex);
    if (!slot.shared) {
      const LoadedSession& s = sessions_[session];
      slot.shared = std::make_shared<const ClosedSession>(s.session, s.setup, *s.plant);
    }
    return slot.shared;
  }

  // One pending run of the session is over (done or failed).
  void Release(std::size_t session) {
    Slot& slot = slots_[session];
    const std::lock_guard<std::mutex> lock(slot.mutex);
    if (slot.pending > 0 && --slot.pending == 0) slot.shared.reset();
  }

 private:
  struct Slot {
    std::mutex mutex;
    std::shared_ptr<const ClosedSession> shared;  // guarded by mutex
    std::size_t pending = 0;                      // guarded by mutex
  };
  const std::vector<LoadedSession>& sessions_;
  std::vector<Slot> slots_;
};

// One closed run from its partial directory to its run directory.
void ExecuteClosedRun(const RunPlan& p, const LoadedSession& s, SharedSessions& shared,
                      const ReplayRequest& request, const PlantSource* plant, RunResult& r,
                      std::atomic<std::uint64_t>& units) {
  DiscardPartial(p);
  DescribeRun(p, s, r);
  const std::shared_ptr<const ClosedSession> state = shared.Acquire(p.session);
  ComputeClosedRun(p, s, *state, request, plant, r, units);
  PublishRun(p, request, r);
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The metrics a summary row states (lengths through mm: for the table only).
RunResult RunOfRow(const session::SummaryRow& row, const RunPlan& p) {
  RunResult r;
  r.session = row.session;
  r.epsilon = p.epsilon;
  r.coordinator = p.coordinator;
  r.dir = p.dir;
  for (int i = 0; i < 2; ++i) {
    for (int a = 0; a < 2; ++a) {
      r.metrics.rms_e[i][a] = row.rms_e[i][a];
      r.metrics.max_e[i][a] = row.max_e[i][a];
    }
  }
  r.metrics.max_e_a = row.max_e_a;
  r.metrics.frac_outside = row.frac_outside;
  r.metrics.engaged_frac = row.engaged_frac;
  r.metrics.switches = static_cast<long>(row.switches);
  r.metrics.rms_r = row.rms_r;
  r.metrics.samples = static_cast<long>(row.samples);
  r.note = row.note;
  r.status = row.status;
  r.cause = row.cause;
  r.source = row.source;
  r.source_status = row.source_status;
  r.subject_id = row.subject_id;
  r.subject_group = row.subject_group;
  return r;
}

// --resume: the run directory as a result when this same request made it (the provenance
// in its session.yaml equals the plan's key for key, and its summary row reads back);
// otherwise nothing, and the run is computed again.
std::optional<RunResult> KeptRun(const RunPlan& p, const LoadedSession& s,
                                 const ReplayRequest& request, const PlantSource* plant) {
  std::error_code ec;
  const fs::path row_file = p.dir / "summary.csv";
  if (!fs::exists(p.dir / session::kSessionYaml, ec) || !fs::exists(row_file, ec)) return {};
  try {
    const YAML::Node yaml = YAML::LoadFile((p.dir / session::kSessionYaml).string());
    const YAML::Node kept = yaml["config"][experiment::kReplayConfigKey];
    const YAML::Node wanted = Provenance(s, p, request.mode, plant, request.keep, request.compress);
    if (!kept.IsMap() || kept.size() != wanted.size()) return {};
    for (const auto& item : wanted) {
      const std::string key = item.first.as<std::string>();
      if (!kept[key] || YAML::Dump(kept[key]) != YAML::Dump(item.second)) return {};
    }
    const std::string text = ReadText(row_file);
    const std::vector<session::SummaryRow> rows = session::ReadSummaryCsv(row_file);
    if (text.rfind(SummaryHeader(), 0) != 0 || rows.size() != 1 ||
        rows[0].run_dir != p.dir.filename().string()) {
      return {};
    }
    RunResult r = RunOfRow(rows[0], p);
    r.summary_line = text.substr(SummaryHeader().size());
    r.resumed = true;
    return r;
  } catch (const std::exception&) {
    return {};  // unreadable: computed again
  }
}

// Runs the plans not yet done in parallel into result.runs (one per plan, same order),
// reporting progress from the calling thread; once request.stop is set no run starts. The
// first failed run's error is rethrown once all workers stopped.
void ExecuteRuns(const ReplayRequest& request, const ReplayHooks& hooks,
                 const std::vector<LoadedSession>& sessions, const std::vector<RunPlan>& plans,
                 std::vector<char>& done, ReplayResult& result) {
  // The pool: workers take runs by index; each run builds its own loop, coordinator and
  // plant from its session's immutable shared state, so no mutable state is shared beyond
  // the counters below and the shared sessions' slots.
  const std::size_t n = plans.size();
  SharedSessions shared(sessions, plans, done);
  std::vector<std::exception_ptr> errors(n);
  std::vector<std::atomic<std::uint64_t>> units(n);
  for (std::size_t k = 0; k < n; ++k) units[k].store(done[k] ? kRunUnits : 0);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::condition_variable changed;
  auto stopping = [&] { return failed.load() || (request.stop && request.stop->load() != 0); };
  auto work = [&] {
    while (!stopping()) {
      const std::size_t k = next.fetch_add(1);
      if (k >= n) break;
      if (done[k]) continue;
      try {
        const LoadedSession& s = sessions[plans[k].session];
        ExecuteClosedRun(plans[k], s, shared, request, s.plant, result.runs[k], units[k]);
        done[k] = 1;  // each index is written by the one worker that took it
      } catch (...) {
        errors[k] = std::current_exception();
        failed.store(true);
      }
      shared.Release(plans[k].session);
      units[k].store(kRunUnits);
      changed.notify_one();
    }
  };
  unsigned jobs = request.jobs > 0 ? request.jobs : UsableCpus();
  jobs = static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(jobs, n)));
  std::atomic<unsigned> active{jobs};
  std::vector<std::thread> pool;
  for (unsigned j = 0; j < jobs; ++j) {
    pool.emplace_back([&] {
      work();
      active.fetch_sub(1);
      changed.notify_one();
    });
  }
  {
    std::unique_lock<std::mutex> lock(mutex);
    const std::uint64_t total = kRunUnits * n;
    while (active.load() > 0) {
      changed.wait_for(lock, std::chrono::milliseconds(100));
      if (hooks.progress) {
        std::uint64_t sum = 0;
        for (const auto& u : units) sum += u.load();
        hooks.progress(sum, total);
      }
    }
  }
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

// fn(i) for every i < count on `jobs` threads (an index whose errors[i] is set is skipped,
// an exception fn throws goes to errors[i]) while `meanwhile` runs on this thread; returns
// when both are done and rethrows what `meanwhile` threw.
template <class Fn, class Meanwhile>
void OnWorkers(unsigned jobs, std::size_t count, std::vector<std::exception_ptr>& errors, Fn&& fn,
               Meanwhile&& meanwhile) {
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  for (unsigned j = 0; j < jobs; ++j) {
    pool.emplace_back([&] {
      for (std::size_t i = next++; i < count; i = next++) {
        if (errors[i]) continue;
        try {
          fn(i);
        } catch (...) {
          errors[i] = std::current_exception();
        }
      }
    });
  }
  std::exception_ptr own;
  try {
    meanwhile();
  } catch (...) {
    own = std::current_exception();
  }
  for (std::thread& t : pool) t.join();
  if (own) std::rethrow_exception(own);
}

// One group of signal runs of a session: the runs alive while they are fed, what failed and
// what was published (the state StreamSignalRuns' two ways of feeding a group share).
struct SignalGroup {
  const LoadedSession& session;
  std::vector<std::size_t> plans;  // indices into the sweep's plans
  bool samples;                    // the runs keep samples.csv
  std::vector<std::unique_ptr<SignalRun>> runs;
  std::vector<std::exception_ptr> errors;
  std::vector<char> published;

  SignalGroup(const LoadedSession& s, std::vector<std::size_t> group, bool keep_samples)
      : session(s),
        plans(std::move(group)),
        samples(keep_samples),
        runs(plans.size()),
        errors(plans.size()),
        published(plans.size(), 0) {}
  std::size_t size() const { return plans.size(); }
  bool failed() const {
    return std::any_of(errors.begin(), errors.end(),
                       [](const std::exception_ptr& e) { return e != nullptr; });
  }
};

// What every group's runs share: the sweep, its plans and results, the workers, progress.
struct SignalSweep {
  const ReplayRequest& request;
  const ReplayHooks& hooks;
  const std::vector<RunPlan>& plans;
  ReplayResult& result;
  unsigned jobs;
  std::uint64_t done_units;
  std::uint64_t total_units;

  bool stopping() const { return request.stop && request.stop->load() != 0; }
  // Run i of the group, opened in its partial directory.
  void Open(SignalGroup& g, std::size_t i) const {
    const RunPlan& p = plans[g.plans[i]];
    DiscardPartial(p);
    DescribeRun(p, g.session, result.runs[g.plans[i]]);
    g.runs[i] = std::make_unique<SignalRun>(
        g.session, p,
        Provenance(g.session, p, request.mode, nullptr, request.keep, request.compress), g.samples);
  }
  // Run i of the group closed, published, and its writer gone.
  void Finish(SignalGroup& g, std::size_t i) const {
    RunResult& r = result.runs[g.plans[i]];
    r.metrics = g.runs[i]->Close();
    g.runs[i].reset();
    PublishRun(plans[g.plans[i]], request, r);
    g.published[i] = 1;
  }
};

// A session held in memory needs no shared pass: each worker replays whole runs from it, one
// after another (as many runs alive as workers), while this thread reports progress.
void ReplayHeldGroup(const SignalSweep& sweep, SignalGroup& g) {
  const std::size_t m = g.size();
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t completed = 0;  // guarded by mutex
  OnWorkers(
      sweep.jobs, m, g.errors,
      [&](std::size_t i) {
        struct Count {  // counts the run however it ends, and wakes the progress loop
          std::mutex& mutex;
          std::condition_variable& changed;
          std::size_t& n;
          ~Count() {
            {
              const std::lock_guard<std::mutex> lock(mutex);
              ++n;
            }
            changed.notify_one();
          }
        } count{mutex, changed, completed};
        if (sweep.stopping()) return;
        sweep.Open(g, i);
        g.runs[i]->Feed(g.session.session.records);
        sweep.Finish(g, i);
      },
      [&] {
        std::unique_lock<std::mutex> lock(mutex);
        while (completed < m) {
          changed.wait_for(lock, std::chrono::milliseconds(50));
          if (sweep.hooks.progress) {
            sweep.hooks.progress(sweep.done_units + kRunUnits * completed, sweep.total_units);
          }
        }
      });
}

// The chunks of a session read again from disk, one pass for the whole group: the workers
// feed chunk k to every run while this thread reads chunk k + 1 into the other buffer. The
// rows are the ones LoadSessions counted and checked; a file that changed since is a data
// error.
void StreamGroup(const SignalSweep& sweep, SignalGroup& g,
                 std::array<std::unique_ptr<session::TickRecord[]>, 2>& chunks,
                 std::chrono::steady_clock::time_point& last_progress) {
  const LoadedSession& s = g.session;
  const std::size_t m = g.size();
  session::SampleReader reader(s.path);
  std::size_t left = s.rows;
  auto next_chunk = [&](std::size_t slot) -> std::span<const session::TickRecord> {
    const std::size_t want = std::min(left, kChunkRecords);
    session::TickRecord* to = chunks[slot].get();
    std::size_t got = 0;
    while (got < want) {
      const std::size_t more = reader.Read({to + got, want - got});
      if (more == 0) break;
      got += more;
    }
    if (got < want) {
      throw Error(ExitCode::kDataError,
                  s.path.string() + ": the samples changed while they were replayed: " +
                      std::to_string(s.rows) + " rows when the session was checked, " +
                      std::to_string(s.rows - left + got) + " now");
    }
    left -= got;
    return {to, got};
  };
  std::size_t slot = 0, fed = 0;
  std::span<const session::TickRecord> current;
  OnWorkers(
      sweep.jobs, m, g.errors, [&](std::size_t i) { sweep.Open(g, i); },
      [&] { current = next_chunk(slot); });
  while (!current.empty() && !g.failed() && !sweep.stopping()) {
    std::span<const session::TickRecord> next;
    OnWorkers(
        sweep.jobs, m, g.errors, [&](std::size_t i) { g.runs[i]->Feed(current); },
        [&] { next = next_chunk(1 - slot); });
    fed += current.size();
    slot = 1 - slot;
    current = next;
    const auto now = std::chrono::steady_clock::now();
    if (sweep.hooks.progress && now - last_progress >= std::chrono::milliseconds(100)) {
      last_progress = now;
      sweep.hooks.progress(sweep.done_units + m * kRunUnits * fed / s.rows, sweep.total_units);
    }
  }
  if (!g.failed() && !sweep.stopping()) {
    OnWorkers(
        sweep.jobs, m, g.errors, [&](std::size_t i) { sweep.Finish(g, i); }, [] {});
  }
}

// Signal mode: the runs of each session fed from one pass over its samples (up to a group
// of runs per pass), so memory does not grow with the session: two chunks of records and
// each run's coordinator, metrics and writer. Once request.stop is set the runs of the pass
// in flight are dropped (their partial directories removed) and no pass starts; a run that
// failed keeps its partial directory, which says why. The first failed run's error is
// rethrown after the pass it failed in.
void StreamSignalRuns(const ReplayRequest& request, const ReplayHooks& hooks,
                      const std::vector<LoadedSession>& sessions, const std::vector<RunPlan>& plans,
                      std::vector<char>& done, ReplayResult& result) {
  const std::size_t n = plans.size();
  unsigned jobs = request.jobs > 0 ? request.jobs : UsableCpus();
  jobs = static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(jobs, n)));
  SignalSweep sweep{
      request,
      hooks,
      plans,
      result,
      jobs,
      kRunUnits * static_cast<std::uint64_t>(std::count(done.begin(), done.end(), char{1})),
      kRunUnits * n};
  std::array<std::unique_ptr<session::TickRecord[]>, 2> chunks;
  for (auto& c : chunks) c.reset(new session::TickRecord[kChunkRecords]);
  auto last_progress = std::chrono::steady_clock::now();
  std::exception_ptr first_error;

  for (std::size_t si = 0; si < sessions.size() && !first_error && !sweep.stopping(); ++si) {
    const LoadedSession& s = sessions[si];
    std::vector<std::size_t> pending;
    for (std::size_t k = 0; k < n; ++k) {
      if (plans[k].session == si && !done[k]) pending.push_back(k);
    }
    const bool samples = request.keep == KeepSamples::kSamples ||
                         (request.keep == KeepSamples::kFailed &&
                          SourceStatusName(s.session.metadata.status) != "complete");
    const bool held = s.rows > 0 && s.session.records.size() == s.rows;
    const std::size_t group_size = held      ? pending.size()
                                   : samples ? kSignalGroupWithSamples
                                             : kSignalGroupSummaryOnly;
    for (std::size_t at = 0; at < pending.size() && !first_error && !sweep.stopping();
         at += group_size) {
      SignalGroup g(s,
                    std::vector<std::size_t>(
                        pending.begin() + static_cast<std::ptrdiff_t>(at),
                        pending.begin() +
                            static_cast<std::ptrdiff_t>(std::min(pending.size(), at + group_size))),
                    samples);
      try {
        if (held) {
          ReplayHeldGroup(sweep, g);
        } else {
          StreamGroup(sweep, g, chunks, last_progress);
        }
      } catch (...) {
        first_error = std::current_exception();
      }
      for (std::size_t i = 0; i < g.size(); ++i) {
        if (g.published[i]) {
          done[g.plans[i]] = 1;
          sweep.done_units += kRunUnits;
          continue;
        }
        g.runs[i].reset();
        if (g.errors[i]) {
          // A failed run's partial directory stays: its session.yaml says why (io_error, the
          // rows on disk), as in closed mode.
          if (!first_error) first_error = g.errors[i];
          continue;
        }
        std::error_code ec;  // the run was dropped: its partial directory goes with it
        fs::remove_all(plans[g.plans[i]].partial, ec);
      }
      if (hooks.progress) hooks.progress(sweep.done_units, sweep.total_units);
    }
  }
  if (first_error) std::rethrow_exception(first_error);
}

// The summary goes to a temporary file renamed into place, so it is whole or absent
// (WriteFileAtomically: a symlink planted at either name is never written through).
void WriteSummary(const fs::path& summary_csv, const std::string& csv) {
  WriteFileAtomically(summary_csv, csv);
}

// OUT/shard.yaml: the shard, what decides the sweep's runs and rows (compared by the merge)
// and the full run list.
void WriteShardFile(const ReplayRequest& request, const std::vector<LoadedSession>& sessions,
                    const std::vector<RunPlan>& all_plans, const PlantSource* plant) {
  YAML::Node provenance(YAML::NodeType::Map);
  provenance["tool_version"] = std::string(kVersion);
  provenance["mode"] = std::string(config::EnumName(request.mode));
  if (plant != nullptr) provenance["plant"] = plant->Name();
  provenance["keep"] = std::string(config::EnumName(request.keep));
  provenance["compress"] = request.compress;
  YAML::Node list(YAML::NodeType::Sequence);
  for (const LoadedSession& s : sessions) {
    YAML::Node entry(YAML::NodeType::Map);
    entry["path"] = fs::absolute(s.path).lexically_normal().string();
    entry["start_time_utc"] = s.session.metadata.start_time_utc;
    if (s.plant != nullptr && s.plant != plant) entry["plant"] = s.plant->Name();
    entry["subject"] = s.setup.config.subject.id;  // a manifest's, or the session's own
    YAML::Node coordinators(YAML::NodeType::Sequence);
    for (coord::CoordinatorType c : s.coordinators) {
      coordinators.push_back(std::string(coord::CoordinatorTypeName(c)));
    }
    entry["coordinators"] = coordinators;
    list.push_back(entry);
  }
  provenance["sessions"] = list;
  YAML::Node epsilons(YAML::NodeType::Sequence);
  for (double e : request.epsilons) epsilons.push_back(FormatYamlNumber(e));
  provenance["epsilon_m"] = epsilons;
  YAML::Node overrides(YAML::NodeType::Sequence);
  for (const std::string& o : request.overrides) overrides.push_back(o);
  provenance["overrides"] = overrides;
  std::vector<std::string> runs;
  for (const RunPlan& p : all_plans) runs.push_back(p.dir.filename().string());
  WriteFileAtomically(request.out / kShardYaml, ShardFileText(request.shard, provenance, runs));
}

}  // namespace

ReplayResult RunSweep(const ReplayRequest& request, const ReplayHooks& hooks) {
  CheckRequest(request);
  ReplayResult result;
  result.mode = request.mode;

  // Load and check everything before any output exists.
  std::vector<LoadedSession> sessions = LoadSessions(request, result, hooks);
  const SessionTruthPlant truth;
  const PlantSource* plant =
      request.mode == ReplayMode::kClosed ? (request.plant ? request.plant : &truth) : nullptr;
  for (std::size_t i = 0; i < sessions.size(); ++i) {
    const bool own = i < request.plants.size() && request.plants[i] != nullptr;
    sessions[i].plant = plant != nullptr && own ? request.plants[i] : plant;
  }

  const std::vector<RunPlan> all_plans = PlanRuns(request, sessions);
  std::vector<RunPlan> plans;
  for (std::size_t k = 0; k < all_plans.size(); ++k) {
    if (request.shard.Contains(k)) plans.push_back(all_plans[k]);
  }
  result.listed = all_plans.size();
  result.summary_csv = request.out / "summary.csv";
  const DirectoryLock lock = PrepareOutput(request, result.summary_csv, plans);
  if (request.shard.Sharded()) {
    WriteShardFile(request, sessions, all_plans, plant);
  } else {
    std::error_code ec;  // an unsharded sweep into a shard's directory is a shard no more
    fs::remove(request.out / kShardYaml, ec);
  }

  result.planned = plans.size();
  result.runs.resize(plans.size());
  std::vector<char> done(plans.size(), 0);
  for (std::size_t k = 0; request.resume && k < plans.size(); ++k) {
    if (std::optional<RunResult> kept = KeptRun(plans[k], sessions[plans[k].session], request,
                                                sessions[plans[k].session].plant)) {
      result.runs[k] = std::move(*kept);
      done[k] = 1;
      ++result.resumed;
    }
  }
  if (request.mode == ReplayMode::kSignal) {
    StreamSignalRuns(request, hooks, sessions, plans, done, result);
  } else {
    ExecuteRuns(request, hooks, sessions, plans, done, result);
  }
  // Interrupted: the summary lists the runs that are done, in plan order.
  std::vector<RunResult> finished;
  for (std::size_t k = 0; k < plans.size(); ++k) {
    if (done[k]) finished.push_back(std::move(result.runs[k]));
  }
  result.runs = std::move(finished);
  result.interrupted = result.runs.size() < plans.size();
  result.computed = result.runs.size() - result.resumed;
  for (const RunResult& r : result.runs) {
    if (!r.note.empty() && !r.resumed) {
      Note(result, hooks, r.dir.filename().string() + ": " + r.note);
    }
  }

  WriteSummary(result.summary_csv, SummaryCsv(result));
  return result;
}

}  // namespace fhc::replay
