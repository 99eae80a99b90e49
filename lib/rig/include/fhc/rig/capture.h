// fhc-capture's library side: run an exercise on the rig (the simulated one by
// default, or real robots through a DAQ backend) and record a session (DESIGN §7–8).
//
// Per tick, paced on absolute deadlines:
//   wait → read counts → ControlLoop::Step → safety supervisor → write volts → push record
// The tick does not allocate, lock, throw or do I/O: records leave through the
// SessionWriter's SPSC ring to its writer thread. A supervisor trip writes 0 V in the tick
// that detects it and ends the run; so does a stop signal (stop_signals.h) or a failed
// session write (status io_error). The session is then closed
// properly with its status (complete | safety_stop | interrupted), the events (load
// changes, the trip, overruns, scheduling notes) and the summary metrics.
//
// Teach-in (--teach) records the cuffs with the drives at 0 V (the sim opens its amplifiers
// and a scripted "therapist" moves the arm along the exercise's arm path) and writes the
// taught trajectory as trajectory.csv in the session directory, usable as an exercise.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/control/trajectory.h"
#include "fhc/coord/coordinator.h"
#include "fhc/core/status.h"
#include "fhc/daq/daq_device.h"
#include "fhc/experiment/resolve.h"
#include "fhc/rig/control_loop.h"
#include "fhc/rig/sim_daq.h"
#include "fhc/rig/supervisor.h"
#include "fhc/session/metrics.h"
#include "fhc/session/session.h"

namespace fhc::rig {

/// What the command line asks for (apps/fhc-capture.cpp fills it).
struct CaptureRequest {
  experiment::ConfigSources sources;       ///< files, exercise, --set overrides
  std::optional<std::string> coordinator;  ///< --coordinator none|crisp|fuzzy|predictive
  std::optional<double> epsilon;           ///< --epsilon, in metres
  std::optional<double> duration;          ///< --duration S
  std::optional<std::string> pace;         ///< --pace realtime|free
  bool teach = false;
  std::filesystem::path out;
  bool force = false;
};

/// The overrides the shortcut options stand for, appended after --set (so they win).
/// Throws fhc::Error(kUsage) for values the options do not accept.
std::vector<std::string> ShortcutOverrides(const CaptureRequest& request);

/// How a realtime capture is doing (CaptureHooks::realtime_progress).
struct RealtimeProgress {
  double elapsed_s = 0;       ///< exercise time done [s]
  double total_s = 0;         ///< exercise length [s]
  long overruns = 0;          ///< so far
  double latency_p99_us = 0;  ///< wake latency p99 since the previous report (bin upper edge)
  double latency_max_us = 0;  ///< largest wake latency so far
};

/// Callbacks from the (non-real-time parts of the) capture; all optional.
struct CaptureHooks {
  /// Realtime runs only: about once per second, from a monitor thread at normal scheduling
  /// (never from the loop's thread; the loop only updates lock-free counters).
  std::function<void(const RealtimeProgress&)> realtime_progress;
  /// Once per scheduling wish that was not granted, and similar notices.
  std::function<void(std::string_view)> note;
  /// Free-running runs only, every 1000 ticks: ticks done of total.
  std::function<void(long done, long total)> progress;
  /// Free-running runs only: every record, after it went to the writer (for in-process
  /// consumers such as closed-mode replay, which then need not read the session back).
  std::function<void(const session::TickRecord&)> record;
  /// Free-running runs only: format and write the rows on the loop's own thread instead of
  /// a writer thread (session::WriterOptions::writer_thread). For batch callers that run
  /// one job per core (replay sweeps); a single interactive capture keeps the thread.
  bool write_on_loop_thread = false;
  /// Free-running runs only: false writes no samples.csv (session::WriterOptions::samples),
  /// for batch callers that keep only the records they receive through `record`.
  bool write_samples = true;
  /// Free-running runs only: false writes no "recording" session.yaml when the session
  /// opens, only the final one at its end (session::WriterOptions::announce), for batch
  /// runs computed in a directory that is discarded if the process dies (a replay sweep's
  /// partial run directory).
  bool announce = true;
};

struct CaptureResult {
  std::filesystem::path dir;
  session::SessionStatus status = session::SessionStatus::kComplete;
  ExitCode exit_code = ExitCode::kOk;
  long samples = 0;
  std::optional<Trip> trip;
  std::map<std::string, double> summary;  ///< as in session.yaml
  /// The run metrics behind the summary (against the run's ε; zero for teach-in), for
  /// in-process callers that need them as numbers (closed replay).
  session::RunMetrics metrics;
  std::filesystem::path trajectory_csv;  ///< teach-in output, else empty
  bool teach = false;
  std::vector<std::string> notes;
  /// The coordinator and ε [m] the run used, for every summary to state.
  coord::CoordinatorType coordinator = coord::CoordinatorType::kNone;
  double epsilon = 0;
};

/// The config a request resolves to, as annotated YAML (fhc-capture --print-config).
std::string ResolvedConfigText(const CaptureRequest& request);

/// Resolve the config (kConfig, kNoInput, kUsage), open the backend (kUnavailable), record.
/// For the run, the stop signals end it safely (StopSignalScope, stop_signals.h: status
/// interrupted, exit 130) and SIGPIPE is ignored; both are restored after it.
CaptureResult RunCapture(const CaptureRequest& request, const CaptureHooks& hooks = {});

/// The same on a device the caller made (tests: a SimDaq they can inspect). `sim` is that
/// device when it is the simulated rig (faults, truth columns, teach-in therapist), else
/// nullptr. The device must be unconfigured or configured, not active.
CaptureResult CaptureWith(const experiment::ResolvedConfig& resolved, daq::DaqDevice& device,
                          SimDaq* sim, const std::filesystem::path& out, bool force, bool teach,
                          const CaptureHooks& hooks = {});

/// Control ticks an exercise runs: its duration at the loop rate, both ends included.
long CaptureTicks(double duration, double rate_hz);

/// The part of a capture's set-up that depends on the config but not on its coordinator
/// (type and parameters): the simulated rig the config describes (the arm the exercise is
/// drawn for, the load events), the exercise's trajectory sampled at the loop rate and
/// checked against both robots' workspaces, software joint range and joint speed limit,
/// the run's length in ticks, the start pose of the simulated arm and the controllers'
/// desired joint motion along the trajectory (ControlLoop::DesiredMotion). Most of a short
/// run's set-up: a batch that runs one config under many coordinators or ε (a replay
/// sweep) builds it once and runs every member from it (CaptureWith below), each run the
/// one CaptureWith(resolved, …) would make of plan.RunConfig(…). Immutable once built, so
/// the runs of several threads share one. Not real-time: building allocates and throws the
/// refusals a capture makes before any output exists (kUsage, kConfig).
class CapturePlan {
 public:
  /// `sim`: the runs are on the simulated rig (CaptureWith's `sim` is not nullptr).
  CapturePlan(const experiment::CaptureConfig& config, bool teach, bool sim);

  const experiment::CaptureConfig& config() const noexcept { return config_; }
  bool teach() const noexcept { return teach_; }
  bool sim() const noexcept { return sim_; }
  /// The config of one run: config() with the coordinator `type` and its `params`.
  experiment::CaptureConfig RunConfig(coord::CoordinatorType type,
                                      const coord::CoordinatorParams<double>& params) const;

  // What the runs read (CaptureWith).
  bool have_exercise() const noexcept { return have_exercise_; }
  const model::RigParams& rig() const noexcept { return rig_; }
  const control::Trajectory& trajectory() const noexcept { return trajectory_; }
  long ticks() const noexcept { return ticks_; }
  const Eigen::Vector2d& start_arm_angles() const noexcept { return start_; }
  /// nullptr for teach-in (no controllers).
  const std::shared_ptr<const ControlLoop::DesiredMotion>& desired_motion() const noexcept {
    return desired_;
  }

 private:
  experiment::CaptureConfig config_;
  bool teach_ = false;
  bool sim_ = false;
  bool have_exercise_ = false;
  model::RigParams rig_;
  control::Trajectory trajectory_;
  long ticks_ = 0;
  Eigen::Vector2d start_ = Eigen::Vector2d::Zero();
  std::shared_ptr<const ControlLoop::DesiredMotion> desired_;
};

/// One run of a plan: plan.RunConfig(type, params) captured exactly as
/// CaptureWith(resolved, …) captures that config (the same CaptureRun, fed the plan's
/// trajectory and tables instead of building them). session.yaml stores
/// config::WriteConfig of that config with the keys of `stored_extra` (a map, or null)
/// added at its end (a replay's provenance). `sim` must be given exactly when the plan is a
/// sim plan (else kSoftware). The plan must outlive the call; it is only read.
CaptureResult CaptureWith(const CapturePlan& plan, coord::CoordinatorType type,
                          const coord::CoordinatorParams<double>& params,
                          const YAML::Node& stored_extra, daq::DaqDevice& device, SimDaq* sim,
                          const std::filesystem::path& out, bool force,
                          const CaptureHooks& hooks = {});

/// The one-screen summary fhc-capture prints at the end.
std::string FormatCaptureSummary(const CaptureResult& result);

/// For a run that ended on a trip, what stopped it and, where there is one, the remedy (an
/// overrun burst: the machine did not give the loop its time); "" for a complete run.
/// fhc-capture prints it on stderr, also with -q.
std::string FormatStopReason(const CaptureResult& result);

/// One progress line of a realtime capture ("3.0 / 20.0 s, 0 overruns, wake latency p99 …").
std::string FormatRealtimeProgress(const RealtimeProgress& progress);

}  // namespace fhc::rig
