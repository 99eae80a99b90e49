// A recorded session (DESIGN §8): sessions/NAME/session.yaml (metadata, resolved config,
// columns, events, status, summary) beside sessions/NAME/samples.csv (one row per tick).
// SessionWriter (writer.h) makes them; ReadSession loads them for every other tool.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fhc/config/binder.h"
#include "fhc/core/version.h"
#include "fhc/session/record.h"

namespace fhc::session {

/// Where a session stands. `recording` on disk after the run means the recorder never
/// closed it (crash, SIGKILL, power loss): the data up to the last flush is still valid.
/// `io_error`: writing samples.csv failed (full disk, file-size limit, EIO); the recorder
/// stopped at once and samples.csv holds the rows up to the failure, no more (the
/// "io_error" event names the error and the last row kept).
enum class SessionStatus { kRecording, kComplete, kInterrupted, kSafetyStop, kIoError };
constexpr auto EnumNames(SessionStatus) {
  return std::array{std::pair{std::string_view("recording"), SessionStatus::kRecording},
                    std::pair{std::string_view("complete"), SessionStatus::kComplete},
                    std::pair{std::string_view("interrupted"), SessionStatus::kInterrupted},
                    std::pair{std::string_view("safety_stop"), SessionStatus::kSafetyStop},
                    std::pair{std::string_view("io_error"), SessionStatus::kIoError}};
}

/// Something that happened during the run: a load change, a safety trip, dropped records.
struct SessionEvent {
  double t = 0;      ///< session time [s]
  std::string kind;  ///< e.g. "load_change", "safety_trip", "dropped_records"
  std::map<std::string, std::string> detail;  ///< free key -> value (numbers as FormatYamlNumber)
};
template <class V>
void Visit(V& v, SessionEvent& e) {
  using config::kAllowNan;
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("t", e.t, Unit("s"),
          Range(-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()),
          "session time of the event");
  v.Field("kind", e.kind, "what happened");
  v.Field("detail", e.detail, kOptional, "values describing it");
}

/// Everything session.yaml says besides the column list.
struct SessionMetadata {
  std::string tool = "fhc";  ///< program that recorded it, e.g. "fhc-capture"
  std::string tool_version = kVersion;
  std::string start_time_utc;   ///< ISO-8601, filled by SessionWriter::Open if empty
  std::string end_time_utc;     ///< filled by Close
  std::string backend = "sim";  ///< DAQ backend: sim | comedi | d2k | replay ...
  double rate_hz = 1000;        ///< control rate [Hz]
  bool sim_truth = false;       ///< samples.csv has the true_* columns
  SessionStatus status = SessionStatus::kRecording;
  std::int64_t samples = 0;  ///< rows in samples.csv (set by Close)
  YAML::Node config;         ///< the fully resolved config (rig, control, ...)
  std::vector<SessionEvent> events;
  std::map<std::string, double> summary;  ///< metric name -> value (SI)
};
template <class V>
void Visit(V& v, SessionMetadata& m) {
  using config::kAllowNan;
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("tool", m.tool, "program that recorded the session");
  v.Field("tool_version", m.tool_version, "its version");
  v.Field("start_time_utc", m.start_time_utc, "start, UTC ISO-8601");
  v.Field("end_time_utc", m.end_time_utc, kOptional, "end, UTC ISO-8601 (set at close)");
  v.Field("backend", m.backend, "DAQ backend");
  v.Field("rate_hz", m.rate_hz, Unit("Hz"), Range(1e-3, 1e7), "control rate");
  v.Field("sim_truth", m.sim_truth, "samples.csv has the true_* columns");
  v.Field("status", m.status, "recording until closed");
  v.Field("samples", m.samples, Range(0, 9.2e18), kOptional, "rows in samples.csv (at close)");
  v.List("events", m.events, kOptional, "what happened during the run");
  v.Field("summary", m.summary, kOptional, kAllowNan,
          Range(-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()),
          "summary metrics (SI)");
  v.Field("config", m.config, "the fully resolved config");
}

/// A session loaded from disk.
struct Session {
  std::filesystem::path dir;
  SessionMetadata metadata;
  std::vector<TickRecord> records;  ///< true_* fields are NaN when !metadata.sim_truth
  /// The last line of samples.csv had no newline (the writer died mid-row) and was dropped.
  bool truncated_last_row = false;
  /// Human-readable notes: unfinished session, dropped partial row.
  std::vector<std::string> warnings;

  /// Still "recording" on disk: the recorder never closed it.
  bool unfinished() const { return metadata.status == SessionStatus::kRecording; }
  /// Closed with status io_error: the run went on past the rows samples.csv holds.
  bool cut_by_io_error() const { return metadata.status == SessionStatus::kIoError; }
};

/// A session's samples read a chunk at a time, so a reader's memory does not grow with the
/// session: session.yaml is read and checked when it is constructed, samples.csv (or
/// samples.csv.gz, inflated as it is read) parsed row by row as Read asks for records.
/// Every check ReadSession makes is made here, with the same messages: ReadSession is
/// this reader read to its end. A corrupt row throws when Read reaches it (the rows before
/// it were already returned); the row count against session.yaml and the unfinished /
/// io_error notes come when Read reaches the end of the file.
class SampleReader {
 public:
  /// Opens session `dir`: session.yaml read and checked, the samples file opened and its
  /// header checked. Errors as ReadSession's.
  explicit SampleReader(const std::filesystem::path& dir);
  ~SampleReader();
  SampleReader(const SampleReader&) = delete;
  SampleReader& operator=(const SampleReader&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  const SessionMetadata& metadata() const { return metadata_; }
  /// The metadata, moved out (metadata() is empty afterwards).
  SessionMetadata TakeMetadata() { return std::move(metadata_); }

  /// The next records into `out` (true_* fields NaN without simulated truth); returns how
  /// many, fewer than out.size() only at the end of the file, 0 once everything was read
  /// and the end checks passed. Errors as ReadSession's.
  std::size_t Read(std::span<TickRecord> out);
  /// Records returned so far.
  std::size_t rows() const { return rows_; }
  /// Whether Read has reached the end (and the end checks passed).
  bool finished() const { return finished_; }
  /// The last line had no newline and was dropped (known once finished()).
  bool truncated_last_row() const { return truncated_last_row_; }
  /// ReadSession's warnings so far (complete once finished()).
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// Time of the last record returned (0 before the first).
  double last_t() const { return last_t_; }
  /// A lower bound of the rows still to come that costs nothing to know: session.yaml's
  /// count for a closed session, else 0 (for reserving, never trusted beyond the file size).
  std::size_t ExpectedRows() const;

 private:
  class Source;
  bool NextLine(std::string_view* line);
  void Finish();

  std::filesystem::path dir_, yaml_path_, csv_path_;
  SessionMetadata metadata_;
  std::unique_ptr<Source> source_;
  std::vector<const Column*> order_;
  TickRecord prototype_{};
  std::size_t line_no_ = 1;
  std::size_t rows_ = 0;
  double last_t_ = 0;
  bool truncated_last_row_ = false;
  bool finished_ = false;
  std::vector<std::string> warnings_;
};

/// Load sessions/NAME. Missing directory or session.yaml: kNoInput. Malformed session.yaml,
/// columns that do not match fhc's column table (missing, unknown, wrong unit), or a corrupt
/// row before the last: kDataError naming file and line. An incomplete last row is dropped
/// and reported in truncated_last_row / warnings.
Session ReadSession(const std::filesystem::path& dir);

/// The file names inside a session directory.
inline constexpr std::string_view kSessionYaml = "session.yaml";
inline constexpr std::string_view kSamplesCsv = "samples.csv";

/// Current time as UTC ISO-8601 with milliseconds, e.g. "2026-12-14T03:32:03.123Z".
std::string UtcNowIso8601();

}  // namespace fhc::session
