#include "fhc/rig/capture.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "fhc/config/binder.h"
#include "fhc/control/trajectory.h"
#include "fhc/coord/params.h"
#include "fhc/core/number_format.h"
#include "fhc/core/quantile_histogram.h"
#include "fhc/core/units.h"
#include "fhc/daq/factory.h"
#include "fhc/experiment/trajectory_check.h"
#include "fhc/model/scara.h"
#include "fhc/rig/pacing.h"
#include "fhc/rig/sim_run.h"
#include "fhc/rig/stop_signals.h"
#include "fhc/session/metrics.h"
#include "fhc/session/writer.h"

namespace fhc::rig {
namespace fs = std::filesystem;

namespace {

std::size_t U(int i) { return static_cast<std::size_t>(i); }

// First tick at or after time t [s] (a fault at t acts on the reading of that tick).
long TickAt(double t, double rate_hz) { return static_cast<long>(std::ceil(t * rate_hz - 1e-9)); }

// The faults of SimFaults, applied around the DAQ read and write of the simulated rig. A
// push displaces the joint before the read, so the tick that starts it sees it; sensor
// faults corrupt the reading the controllers and the supervisor get; the twist fault's
// failed amplifiers replace robot 1's command by 0 V after the supervisor (the log keeps
// what the controller commanded).
class SimFaultInjector {
 public:
  SimFaultInjector(const experiment::SimFaults& faults, double rate_hz, SimDaq* sim)
      : faults_(faults), rate_(rate_hz), sim_(sim) {
    auto at = [&](const auto& f) { return f ? TickAt(f->time, rate_hz) : -1; };
    stuck_tick_ = at(faults.sensor_stuck);
    rail_tick_ = at(faults.sensor_rail);
    jump_tick_ = at(faults.sensor_jump);
    push_tick_ = at(faults.joint_push);
    twist_tick_ = at(faults.twist);
    overrun_tick_ = at(faults.overrun_burst);
    offset_tick_ = at(faults.command_offset);
    if (faults.joint_push) push_ticks_ = std::lround(faults.joint_push->duration * rate_hz);
  }

  bool active() const noexcept {
    return sim_ != nullptr &&
           (stuck_tick_ >= 0 || rail_tick_ >= 0 || jump_tick_ >= 0 || push_tick_ >= 0 ||
            twist_tick_ >= 0 || overrun_tick_ >= 0 || offset_tick_ >= 0);
  }

  // The command offset takes effect in the tick it is due (ControlLoop keeps it).
  void BeforeStep(long k, ControlLoop& loop) const noexcept {
    if (sim_ == nullptr || k != offset_tick_) return;
    const experiment::CommandOffsetFault& f = *faults_.command_offset;
    loop.SetCommandOffset(f.robot - 1, f.offset);
  }

  // Extra time the tick spends (overrun burst) [s].
  double StallSeconds(long k) const noexcept {
    if (overrun_tick_ < 0 || k < overrun_tick_ ||
        k >= overrun_tick_ + faults_.overrun_burst->ticks) {
      return 0.0;
    }
    return faults_.overrun_burst->stall;
  }

  void BeforeRead(long k) noexcept {
    if (sim_ == nullptr) return;
    const bool push = push_tick_ >= 0 && k >= push_tick_ && k < push_tick_ + push_ticks_;
    if (!push) return;
    model::RigPlant& plant = sim_->plant();
    model::RigState state = plant.State();
    const experiment::PushFault& f = *faults_.joint_push;
    state.robot[U(f.robot - 1)].q(f.joint - 1) += f.speed / rate_;
    plant.SetState(state);
  }

  // What the failed amplifiers of the twist fault deliver instead of the command.
  void BeforeWrite(long k, daq::DaqCommand& command) const noexcept {
    if (sim_ == nullptr || twist_tick_ < 0 || k < twist_tick_) return;
    command.motor_volts[U(daq::JointIndex(1, 1))] = 0.0;
    command.motor_volts[U(daq::JointIndex(1, 2))] = 0.0;
  }

  void AfterRead(long k, daq::DaqReading& reading) noexcept {
    if (sim_ == nullptr) return;
    if (stuck_tick_ >= 0 && k >= stuck_tick_) {
      const experiment::SensorFault& f = *faults_.sensor_stuck;
      const int j = daq::JointIndex(f.robot, f.joint);
      if (k == stuck_tick_) stuck_counts_ = reading.counts[U(j)];
      reading.counts[U(j)] = stuck_counts_;
    }
    if (jump_tick_ >= 0 && k >= jump_tick_) {
      const experiment::JumpFault& f = *faults_.sensor_jump;
      const int j = daq::JointIndex(f.robot, f.joint);
      const std::int32_t full = daq::MaxCount(sim_->channel_map().joints[U(j)]);
      reading.counts[U(j)] = std::clamp(reading.counts[U(j)] + f.counts, 0, full);
    }
    if (rail_tick_ >= 0 && k >= rail_tick_) {
      const experiment::RailFault& f = *faults_.sensor_rail;
      const int j = daq::JointIndex(f.robot, f.joint);
      reading.counts[U(j)] = f.high ? daq::MaxCount(sim_->channel_map().joints[U(j)]) : 0;
    }
  }

 private:
  experiment::SimFaults faults_;
  double rate_;
  SimDaq* sim_;
  long stuck_tick_ = -1, rail_tick_ = -1, jump_tick_ = -1, push_tick_ = -1, twist_tick_ = -1,
       overrun_tick_ = -1, offset_tick_ = -1;
  long push_ticks_ = 0;
  std::int32_t stuck_counts_ = 0;
};

void SpinFor(double seconds) noexcept {
  if (seconds <= 0) return;
  const std::int64_t until = MonotonicNs() + static_cast<std::int64_t>(seconds * 1e9);
  while (MonotonicNs() < until) {
  }
}

// Running summary of the tick records (allocation-free Add, memory independent of the run's
// length): the loop's timing here, the run metrics by lib/session's one implementation.
class SummaryAccumulator {
 public:
  explicit SummaryAccumulator(double epsilon) : metrics_(epsilon) {}

  void Add(const session::TickRecord& r) noexcept {
    latency_.Add(Nanoseconds(r.loop.latency_us));
    busy_.Add(Nanoseconds(r.loop.busy_us));
    ++n_;
    metrics_.Add(r);
    last_t_ = r.t;
    overruns_ = r.loop.overruns;
    if (r.loop.latency_us > max_latency_us_) max_latency_us_ = r.loop.latency_us;
  }

  long count() const noexcept { return n_; }
  long overruns() const noexcept { return static_cast<long>(overruns_); }
  session::RunMetrics metrics() const noexcept { return metrics_.Result(); }
  double max_latency_us() const noexcept { return max_latency_us_; }

  std::map<std::string, double> Finish(bool teach) {
    std::map<std::string, double> s;
    s["samples"] = static_cast<double>(n_);
    s["duration_s"] = n_ > 0 ? last_t_ : 0.0;
    s["overruns"] = static_cast<double>(overruns_);
    Percentiles("latency_us", latency_, s);
    Percentiles("busy_us", busy_, s);
    if (teach) return s;
    session::AddMetricsToSummary(metrics_.Result(), s);
    return s;
  }

 private:
  // The loop times its ticks in whole nanoseconds and logs ns · 1e-3 µs; rounding back
  // recovers the integer, and the summary states it as the log does (same expression).
  static std::int64_t Nanoseconds(double us) noexcept { return std::llround(us * 1e3); }
  static double Microseconds(std::uint64_t ns) { return static_cast<double>(ns) * 1e-3; }

  // README "Run metrics": exact up to 65.5 µs, at most 0.1 % low above, max exact.
  static void Percentiles(const std::string& name, const QuantileHistogram& h,
                          std::map<std::string, double>& s) {
    if (h.count() == 0) return;
    s[name + "_p50"] = Microseconds(h.Quantile(0.5));
    s[name + "_p99"] = Microseconds(h.Quantile(0.99));
    s[name + "_p99.9"] = Microseconds(h.Quantile(0.999));
    s[name + "_max"] = Microseconds(h.max());
  }

  QuantileHistogram latency_, busy_;
  session::MetricsAccumulator metrics_;
  long n_ = 0;
  double last_t_ = 0;
  std::int64_t overruns_ = 0;
  double max_latency_us_ = 0;
};

std::string Num(double v) { return FormatYamlNumber(v); }

// Progress of a realtime run, published by the loop through relaxed atomics (a lock-free
// latency histogram, no allocation, no lock) and reported about once per second by a
// monitor thread at normal scheduling.
class RealtimeMonitor {
 public:
  static constexpr int kBins = 256;  // 10 µs bins: 0 … 2.55 ms, the last open-ended
  static constexpr double kBinUs = 10.0;

  RealtimeMonitor(double rate_hz, long ticks, std::function<void(const RealtimeProgress&)> hook)
      : rate_(rate_hz), ticks_total_(ticks), hook_(std::move(hook)) {
    for (auto& b : bins_) b.store(0, std::memory_order_relaxed);
  }
  ~RealtimeMonitor() { Stop(); }
  RealtimeMonitor(const RealtimeMonitor&) = delete;
  RealtimeMonitor& operator=(const RealtimeMonitor&) = delete;

  // Start before the loop thread takes SCHED_FIFO (a new thread inherits the policy).
  void Start() {
    thread_ = std::thread([this] { Watch(); });
  }
  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  // The loop, every tick. noexcept, lock-free.
  void Add(long tick, double latency_us, long overruns) noexcept {
    const int bin = std::clamp(static_cast<int>(latency_us / kBinUs), 0, kBins - 1);
    bins_[U(bin)].fetch_add(1, std::memory_order_relaxed);
    overruns_.store(overruns, std::memory_order_relaxed);
    if (latency_us > max_us_.load(std::memory_order_relaxed))
      max_us_.store(latency_us, std::memory_order_relaxed);
    ticks_.store(tick + 1, std::memory_order_release);
  }

 private:
  void Watch() {
    std::array<std::uint64_t, kBins> seen{};
    std::unique_lock<std::mutex> lock(mutex_);
    while (!wake_.wait_for(lock, std::chrono::seconds(1), [this] { return stop_; })) {
      RealtimeProgress p;
      const long done = ticks_.load(std::memory_order_acquire);
      p.elapsed_s = static_cast<double>(std::max<long>(done - 1, 0)) / rate_;
      p.total_s = static_cast<double>(ticks_total_ - 1) / rate_;
      p.overruns = overruns_.load(std::memory_order_relaxed);
      p.latency_max_us = max_us_.load(std::memory_order_relaxed);
      std::array<std::uint64_t, kBins> now{};
      std::uint64_t n = 0;
      for (int b = 0; b < kBins; ++b) {
        now[U(b)] = bins_[U(b)].load(std::memory_order_relaxed);
        n += now[U(b)] - seen[U(b)];
      }
      std::uint64_t below = 0;
      const std::uint64_t rank = n - n / 100;  // the p99 sample's rank (1-based)
      for (int b = 0; b < kBins && n > 0; ++b) {
        below += now[U(b)] - seen[U(b)];
        if (below >= rank) {
          p.latency_p99_us = b + 1 < kBins ? (b + 1) * kBinUs : p.latency_max_us;
          break;
        }
      }
      seen = now;
      lock.unlock();
      try {
        hook_(p);
      } catch (...) {  // a failing progress line must not end the capture
      }
      lock.lock();
    }
  }

  double rate_;
  long ticks_total_;
  std::function<void(const RealtimeProgress&)> hook_;
  std::array<std::atomic<std::uint64_t>, kBins> bins_;
  std::atomic<long> ticks_{0};
  std::atomic<long> overruns_{0};
  std::atomic<double> max_us_{0.0};
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
};
static_assert(std::atomic<std::uint64_t>::is_always_lock_free);
static_assert(std::atomic<double>::is_always_lock_free);

// Teach-in output: window means of the measured cuff positions at 50 Hz knots (the natural
// spline of Trajectory::LoadCsv through them is smooth; through raw 1 kHz samples it would
// carry the potentiometers' 0.1 mm quantisation into the feedforward's accelerations).
void WriteTaughtTrajectory(const fs::path& path, const std::vector<std::array<double, 4>>& cuffs,
                           double rate_hz) {
  constexpr double kKnotInterval = 0.02;  // s
  const long half = std::max<long>(1, std::lround(0.5 * kKnotInterval * rate_hz));
  const long n = static_cast<long>(cuffs.size());
  std::vector<control::CuffCsvRow> rows;
  const long step = 2 * half;
  for (long centre = 0; centre < n; centre += step) {
    std::array<double, 4> mean{};
    long count = 0;
    for (long k = std::max<long>(0, centre - half); k < std::min(n, centre + half); ++k) {
      for (int c = 0; c < 4; ++c) mean[U(c)] += cuffs[static_cast<std::size_t>(k)][U(c)];
      ++count;
    }
    control::CuffCsvRow& row = rows.emplace_back();
    row[0] = static_cast<double>(centre) / rate_hz;
    for (int c = 0; c < 4; ++c) row[U(c + 1)] = mean[U(c)] / static_cast<double>(count);
  }
  control::WriteCuffCsv(path, rows);
}

session::SessionEvent TripEvent(const Trip& trip) {
  session::SessionEvent e;
  e.t = trip.t;
  e.kind = "safety_trip";
  e.detail["cause"] = std::string(TripCauseName(trip.cause));
  e.detail["tick"] = std::to_string(trip.tick);
  e.detail["value"] = Num(trip.value);
  e.detail["limit"] = Num(trip.limit);
  if (trip.cause == TripCause::kInterrupt) {
    e.detail["signal"] = StopSignalName(static_cast<int>(trip.value));
  }
  if (trip.joint >= 0) e.detail["joint"] = daq::JointName(trip.joint);
  if (trip.robot > 0) {
    e.detail["robot"] = std::to_string(trip.robot);
    e.detail["x"] = Num(trip.x);
    e.detail["y"] = Num(trip.y);
    e.detail["reason"] = std::string(trip.reason);
  }
  return e;
}

}  // namespace

long CaptureTicks(double duration, double rate_hz) { return std::lround(duration * rate_hz) + 1; }

std::vector<std::string> ShortcutOverrides(const CaptureRequest& request) {
  std::vector<std::string> out;
  if (request.coordinator) {
    if (!config::ParseEnum<coord::CoordinatorType>(*request.coordinator)) {
      throw Error(ExitCode::kUsage, "--coordinator: '" + *request.coordinator +
                                        "' is not one of none, crisp, fuzzy, predictive");
    }
    out.push_back("control.coordinator.type=" + *request.coordinator);
  }
  if (request.epsilon) {
    coord::CheckEpsilon(*request.epsilon, "--epsilon", ExitCode::kUsage);
    out.push_back("control.coordinator.epsilon=" + Num(*request.epsilon) + " m");
  }
  if (request.duration) {
    if (!(*request.duration > 0) || !std::isfinite(*request.duration)) {
      throw Error(ExitCode::kUsage, "--duration: must be a positive number of seconds, got " +
                                        Num(*request.duration));
    }
    out.push_back("exercise.duration=" + Num(*request.duration) + " s");
  }
  if (request.pace) {
    if (!config::ParseEnum<experiment::Pace>(*request.pace)) {
      throw Error(ExitCode::kUsage, "--pace: '" + *request.pace + "' is not one of realtime, free");
    }
    out.push_back("loop.pace=" + *request.pace);
  }
  return out;
}

namespace {

// One capture: the per-run state, prepared before the loop (non-real-time: validates,
// allocates, opens the session, may throw), ticked like a ros2_control cycle
// (read → update → write, then record) and finished after it (the session closed with
// its status, events and summary). What does not depend on the coordinator comes from the
// plan (CapturePlan), which `config` (the run's) differs from in the coordinator only;
// `stored` is the config as session.yaml states it.
class CaptureRun {
 public:
  CaptureRun(const CapturePlan& plan, const experiment::CaptureConfig& config, YAML::Node stored,
             daq::DaqDevice& device, SimDaq* sim, const fs::path& out, bool force,
             const CaptureHooks& hooks)
      : c_(config),
        plan_(plan),
        device_(device),
        sim_(sim),
        teach_(plan.teach()),
        hooks_(hooks),
        rate_(c_.loop.rate_hz),
        ticks_(plan.ticks()) {
    if (plan.sim() != (sim != nullptr)) {
      throw Error(ExitCode::kSoftware, std::string("capture: a plan for the ") +
                                           (plan.sim() ? "simulated rig" : "hardware") +
                                           " run on the " + (sim ? "simulated rig" : "hardware"));
    }
    PrepareRig();
    OpenSession(std::move(stored), out, force);
    result_.dir = out;
    result_.teach = teach_;
    result_.coordinator = c_.control.coordinator;
    result_.epsilon = c_.control.coordinator_params.epsilon;
    summary_.emplace(c_.control.coordinator_params.epsilon);
    cuffs_.resize(teach_ ? static_cast<std::size_t>(ticks_) : 0);
  }

  void Run();
  CaptureResult Finish();

 private:
  void PrepareRig();
  void OpenSession(YAML::Node stored, const fs::path& out, bool force);
  void AddEvents();

  // The tick. Record is not noexcept: free runs wait for the writer (PushWait may throw
  // its I/O error) and call the record hook; realtime runs only Push.
  void Tick() {
    Read();
    Update();
    Write();
    Record();
  }
  void Read() noexcept;
  void Update() noexcept;
  void Write() noexcept;
  void Record();
  void MoveArm() noexcept;
  void MeasureCuffs() noexcept;
  void Supervise() noexcept;

  const experiment::CaptureConfig& c_;
  const CapturePlan& plan_;
  daq::DaqDevice& device_;
  SimDaq* sim_;
  const bool teach_;
  const CaptureHooks& hooks_;
  const double rate_;
  const long ticks_;
  // Optionals are emplaced by the setup steps, so each is built after the checks before it
  // and in the order the steps act (config refusals, then the device, then the session).
  std::optional<ControlLoop> loop_;
  std::optional<control::ArmJointPath> therapist_;
  std::optional<SafetySupervisor> supervisor_;
  std::optional<SimFaultInjector> faults_;
  bool realtime_ = false;
  std::optional<RealtimeScope> rt_;
  std::unique_ptr<session::SessionWriter> writer_;
  CaptureResult result_;
  std::vector<session::SessionEvent> events_;
  std::optional<SummaryAccumulator> summary_;
  std::vector<std::array<double, 4>> cuffs_;
  std::unique_ptr<RealtimeMonitor> monitor_;

  // Per tick.
  std::optional<DeadlinePacer> pacer_;
  daq::DaqReading reading_;
  long k_ = 0;
  DeadlinePacer::Wake wake_{};
  std::int64_t begin_ = 0;
  daq::DaqStatus read_status_ = daq::DaqStatus::kOk;
  session::TickRecord record_{};
  TickStatus status_{};
  daq::DaqCommand command_{};
  bool tripped_ = false;
};

void CaptureRun::PrepareRig() {
  // Everything that can refuse the configuration does so before the session exists (the
  // plan's checks before these).
  if (!teach_) loop_.emplace(c_.control, plan_.trajectory(), plan_.desired_motion());
  if (teach_ && sim_ != nullptr) therapist_.emplace(c_.exercise.waypoints);
  supervisor_.emplace(c_.safety, c_.control, c_.daq.channels);
  faults_.emplace(c_.sim.faults, rate_, sim_);
  if (sim_ != nullptr) sim_->plant().Reset(plan_.start_arm_angles());
  if (device_.state() == daq::DaqState::kUnconfigured) device_.Configure(c_.daq);
  if (teach_ && sim_ != nullptr) sim_->plant().SetDrivesEnabled(false);
}

void CaptureRun::OpenSession(YAML::Node stored, const fs::path& out, bool force) {
  session::SessionMetadata meta;
  meta.tool = "fhc-capture";
  meta.backend = std::string(device_.Backend());
  meta.rate_hz = rate_;
  meta.sim_truth = sim_ != nullptr;
  meta.config = std::move(stored);
  meta.config["mode"] = teach_ ? "teach" : "exercise";
  realtime_ = c_.loop.pace == experiment::Pace::kRealtime;
  // Memory is locked before the session opens, so tick 0 follows the open within
  // microseconds (the session's start time is the loop's) and the writer's buffers are
  // locked too. A free-running loop at SCHED_FIFO would starve the writer thread; only
  // paced loops ask for real-time scheduling.
  // The progress monitor starts first: its thread keeps normal scheduling and its stack is
  // not part of the memory lock, and the session's start time stays the loop's.
  if (realtime_ && hooks_.realtime_progress) {
    monitor_ = std::make_unique<RealtimeMonitor>(rate_, ticks_, hooks_.realtime_progress);
    monitor_->Start();
  }
  if (realtime_) rt_.emplace(c_.loop);
  // A free-running sim capture is a deterministic computation that can be re-run, so it
  // skips the periodic fdatasync (power-loss protection; it would make the run disk-bound)
  // and syncs once at close; realtime captures, whose data cannot be recomputed, keep it.
  session::WriterOptions writer_options;
  if (!realtime_) {
    writer_options.sync_interval = std::chrono::milliseconds(0);
    writer_options.writer_thread = !hooks_.write_on_loop_thread;
    writer_options.samples = hooks_.write_samples;
    writer_options.announce = hooks_.announce;
  }
  writer_ = session::SessionWriter::Open(out, meta, force, writer_options);
}

void CaptureRun::Run() {
  if (rt_) {
    rt_->ApplyToThisThread();
    for (const std::string& n : rt_->notes()) {
      result_.notes.push_back(n);
      if (hooks_.note) hooks_.note(n);
      events_.push_back({0.0, "scheduling", {{"note", n}}});
    }
  }
  device_.Activate();
  pacer_.emplace(1.0 / rate_, c_.loop.pace);
  writer_->MarkLoopStart();  // the session's start time is tick 0's, not the open's
  pacer_->Start();
  for (k_ = 0; k_ < ticks_; ++k_) {
    wake_ = pacer_->WaitForTick();
    Tick();
    if (tripped_) break;
    if (!realtime_ && hooks_.progress && k_ % 1000 == 0) hooks_.progress(k_, ticks_);
  }
  device_.Deactivate();
  rt_.reset();
  if (monitor_) monitor_->Stop();
  if (!realtime_ && hooks_.progress) hooks_.progress(summary_->count(), summary_->count());
}

// The simulated world moves (overrun stall, joint push, therapist), then the DAQ reads and
// the sensor faults corrupt the reading.
void CaptureRun::Read() noexcept {
  begin_ = MonotonicNs();
  SpinFor(faults_->StallSeconds(k_));
  faults_->BeforeRead(k_);
  if (therapist_) MoveArm();
  read_status_ = device_.Read(reading_);
  faults_->AfterRead(k_, reading_);
}

void CaptureRun::MoveArm() noexcept {
  // The scripted therapist: the arm follows the exercise's arm path exactly (the
  // infinitely stiff limit of a virtual spring on the arm joints); the robots, drives
  // open, are dragged along through the cuff tissue.
  const double t = static_cast<double>(k_) / rate_;
  constexpr double kH = 1e-4;  // s, central difference of the smooth path
  model::RigState state = sim_->plant().State();
  state.arm_q = therapist_->AnglesAt(t);
  state.arm_qd = (therapist_->AnglesAt(t + kH) - therapist_->AnglesAt(t - kH)) / (2 * kH);
  sim_->plant().SetState(state);
}

void CaptureRun::Update() noexcept {
  record_ = session::TickRecord{};
  command_ = daq::DaqCommand{};
  if (loop_) {
    if (k_ == 0) loop_->Reset(reading_);
    faults_->BeforeStep(k_, *loop_);
    command_ = loop_->Step(reading_, record_, status_);
  } else {
    status_ = {};
    MeasureCuffs();
  }
  if (sim_ != nullptr) FillTruth(sim_->plant().truth(), record_);
  record_.loop.latency_us = static_cast<double>(wake_.latency_ns) * 1e-3;
  record_.loop.overruns = pacer_->overruns();
  Supervise();
}

void CaptureRun::MeasureCuffs() noexcept {
  // Teach-in: measured cuffs are the taught trajectory; the drives stay at 0 V.
  record_.t = static_cast<double>(k_) / rate_;
  record_.tick = k_;
  const std::array<Eigen::Vector2d, 2> angles = CalibratedAngles(c_.control, reading_);
  for (int r = 0; r < 2; ++r) {
    const Eigen::Vector2d& q = angles[U(r)];
    for (int j = 0; j < 2; ++j) {
      record_.robot[U(r)].counts[U(j)] = reading_.counts[U(daq::JointIndex(r + 1, j + 1))];
      record_.robot[U(r)].q[U(j)] = q[j];
    }
    const Eigen::Vector2d x = model::ForwardKinematics(c_.control.geometry[U(r)], q);
    for (int a = 0; a < 2; ++a) {
      record_.robot[U(r)].x[U(a)] = x[a];
      record_.robot[U(r)].xd[U(a)] = x[a];
      record_.robot[U(r)].xref[U(a)] = x[a];
      record_.robot[U(r)].qref[U(a)] = q[a];
    }
  }
  cuffs_[static_cast<std::size_t>(k_)] = {record_.robot[0].x[0], record_.robot[0].x[1],
                                          record_.robot[1].x[0], record_.robot[1].x[1]};
}

void CaptureRun::Supervise() noexcept {
  tripped_ =
      supervisor_->Check({&reading_, &record_, read_status_, pacer_->consecutive_overruns(),
                          PendingStopSignal(), writer_->failed(), loop_ ? &status_ : nullptr});
  if (tripped_) {
    command_ = daq::DaqCommand{};
    for (auto& robot : record_.robot) robot.u = {0.0, 0.0};
    record_.loop.fault = static_cast<std::int64_t>(supervisor_->trip().cause);
  }
}

void CaptureRun::Write() noexcept {
  faults_->BeforeWrite(k_, command_);
  device_.Write(command_);
  record_.loop.busy_us = static_cast<double>(MonotonicNs() - begin_) * 1e-3;
}

void CaptureRun::Record() {
  if (realtime_) {
    writer_->Push(record_);
    if (monitor_)
      monitor_->Add(k_, record_.loop.latency_us, static_cast<long>(record_.loop.overruns));
  } else {
    writer_->PushWait(record_);
    if (hooks_.record) hooks_.record(record_);
  }
  summary_->Add(record_);
}

void CaptureRun::AddEvents() {
  const long count = summary_->count();
  const double end_t = count > 0 ? static_cast<double>(count - 1) / rate_ : 0.0;
  for (const model::LoadEvent& e : plan_.rig().load_events) {
    if (e.time > end_t) continue;
    events_.push_back({e.time,
                       "load_change",
                       {{"joint", std::string(config::EnumName(e.joint))},
                        {"kind", std::string(config::EnumName(e.kind))},
                        {"value", Num(e.value)}}});
  }
  if (summary_->overruns() > 0) {
    events_.push_back({end_t,
                       "overruns",
                       {{"count", std::to_string(summary_->overruns())},
                        {"max_latency_us", Num(summary_->max_latency_us())}}});
  }
}

CaptureResult CaptureRun::Finish() {
  // Events: the load changes that happened, the trip, the overruns.
  AddEvents();
  session::SessionStatus status = session::SessionStatus::kComplete;
  if (supervisor_->tripped()) {
    result_.trip = supervisor_->trip();
    events_.push_back(TripEvent(*result_.trip));
    status = result_.trip->cause == TripCause::kInterrupt ? session::SessionStatus::kInterrupted
             : result_.trip->cause == TripCause::kIoError ? session::SessionStatus::kIoError
                                                          : session::SessionStatus::kSafetyStop;
  }
  std::stable_sort(
      events_.begin(), events_.end(),
      [](const session::SessionEvent& a, const session::SessionEvent& b) { return a.t < b.t; });
  result_.summary = summary_->Finish(teach_);
  if (!teach_) result_.metrics = summary_->metrics();
  result_.summary["dropped_records"] = static_cast<double>(writer_->dropped());
  const long count = summary_->count();
  if (teach_) {
    result_.trajectory_csv = result_.dir / "trajectory.csv";
    WriteTaughtTrajectory(
        result_.trajectory_csv,
        std::vector<std::array<double, 4>>(cuffs_.begin(), cuffs_.begin() + count), rate_);
  }
  try {
    writer_->Close(status, events_, result_.summary);
  } catch (const Error& e) {
    if (e.code() != ExitCode::kIoError || !result_.trip) throw;
    char stop[160];
    std::snprintf(stop, sizeof stop, "; the run was stopped at t = %.3f s (tick %ld), 0 V written",
                  result_.trip->t, result_.trip->tick);
    throw Error(ExitCode::kIoError, e.what() + std::string(stop));
  }
  result_.status = status;
  result_.samples = count;
  result_.exit_code = status == session::SessionStatus::kComplete      ? ExitCode::kOk
                      : status == session::SessionStatus::kInterrupted ? ExitCode::kInterrupted
                                                                       : ExitCode::kSafetyStop;
  return std::move(result_);
}

}  // namespace

CapturePlan::CapturePlan(const experiment::CaptureConfig& config, bool teach, bool sim)
    : config_(config), teach_(teach), sim_(sim) {
  // The exercise's trajectory and length; refuses runs that have nothing to follow.
  const experiment::CaptureConfig& c = config_;
  const double rate = c.loop.rate_hz;
  have_exercise_ = !c.exercise.waypoints.empty() || !c.exercise.csv.empty();
  if (!have_exercise_ && !(teach && !sim)) {
    throw Error(ExitCode::kUsage, teach ? "--teach on the sim needs --exercise: the scripted "
                                          "therapist moves the arm along its arm path"
                                        : "no exercise given (--exercise NAME|FILE)");
  }
  if (teach && sim && c.exercise.waypoints.empty()) {
    throw Error(ExitCode::kUsage,
                "--teach on the sim needs an exercise with waypoints (the "
                "scripted therapist follows its arm path), not a CSV");
  }
  rig_ = experiment::SimRigFor(c);
  if (have_exercise_) trajectory_ = experiment::MakeTrajectory(c.exercise, rig_.arm, rate);
  const double duration =
      have_exercise_ ? experiment::ExerciseDuration(c.exercise, trajectory_) : c.exercise.duration;
  if (!(duration > 0)) {
    throw Error(ExitCode::kConfig,
                "exercise.duration: teach-in without an exercise needs a "
                "duration (--duration S)");
  }
  ticks_ = CaptureTicks(duration, rate);
  if (!teach) {
    const std::string source =
        c.exercise.csv.empty() ? "exercise '" + c.exercise.name + "'" : c.exercise.csv.string();
    experiment::CheckTrajectory(trajectory_, c.control,
                                {c.safety.joint_margin, c.safety.max_joint_speed}, source);
    desired_ = ControlLoop::MakeDesiredMotion(c.control, trajectory_);
  }
  if (sim) {
    start_ = have_exercise_ ? experiment::StartArmAngles(c.exercise, rig_.arm, trajectory_)
                            : rig_.arm.joint_rest;
  }
}

experiment::CaptureConfig CapturePlan::RunConfig(
    coord::CoordinatorType type, const coord::CoordinatorParams<double>& params) const {
  experiment::CaptureConfig c = config_;
  c.control.coordinator = type;
  c.control.coordinator_params = params;
  return c;
}

CaptureResult CaptureWith(const experiment::ResolvedConfig& resolved, daq::DaqDevice& device,
                          SimDaq* sim, const fs::path& out, bool force, bool teach,
                          const CaptureHooks& hooks) {
  const CapturePlan plan(resolved.config, teach, sim != nullptr);
  CaptureRun run(plan, resolved.config, YAML::Clone(resolved.resolved), device, sim, out, force,
                 hooks);
  run.Run();
  return run.Finish();
}

CaptureResult CaptureWith(const CapturePlan& plan, coord::CoordinatorType type,
                          const coord::CoordinatorParams<double>& params,
                          const YAML::Node& stored_extra, daq::DaqDevice& device, SimDaq* sim,
                          const fs::path& out, bool force, const CaptureHooks& hooks) {
  const experiment::CaptureConfig config = plan.RunConfig(type, params);
  YAML::Node stored = config::WriteConfig(config);
  if (stored_extra.IsMap()) {
    for (const auto& item : stored_extra) stored[item.first] = item.second;
  }
  CaptureRun run(plan, config, std::move(stored), device, sim, out, force, hooks);
  run.Run();
  return run.Finish();
}

std::string ResolvedConfigText(const CaptureRequest& request) {
  experiment::ConfigSources sources = request.sources;
  for (std::string& o : ShortcutOverrides(request)) sources.overrides.push_back(std::move(o));
  return config::WriteAnnotatedYaml(experiment::ResolveConfig(sources).config);
}

CaptureResult RunCapture(const CaptureRequest& request, const CaptureHooks& hooks) {
  if (request.out.empty()) throw Error(ExitCode::kUsage, "--out DIR is required");
  if (request.sources.exercise.empty() && !request.teach) {
    throw Error(ExitCode::kUsage, "--exercise NAME|FILE is required");
  }
  experiment::ConfigSources sources = request.sources;
  for (std::string& o : ShortcutOverrides(request)) sources.overrides.push_back(std::move(o));
  const experiment::ResolvedConfig resolved = experiment::ResolveConfig(sources);
  StopSignalScope signals;
  if (resolved.config.backend == "sim") {
    SimDaq device(experiment::SimRigFor(resolved.config));
    return CaptureWith(resolved, device, &device, request.out, request.force, request.teach, hooks);
  }
  std::unique_ptr<daq::DaqDevice> device =
      daq::MakeDaqDevice(resolved.config.backend, resolved.config.daq);
  return CaptureWith(resolved, *device, nullptr, request.out, request.force, request.teach, hooks);
}

std::string FormatCaptureSummary(const CaptureResult& r) {
  auto get = [&](const std::string& key) {
    const auto it = r.summary.find(key);
    return it == r.summary.end() ? std::nan("") : it->second;
  };
  char line[256];
  std::string s;
  s += "session   " + r.dir.string() + "\n";
  s += "status    " + std::string(config::EnumName(r.status));
  if (r.trip) {
    s += " (" + std::string(TripCauseName(r.trip->cause));
    if (r.trip->joint >= 0) s += std::string(", ") + daq::JointName(r.trip->joint);
    if (r.trip->robot > 0) {
      std::snprintf(line, sizeof line, ", robot %d at (%.4g, %.4g) m %s", r.trip->robot, r.trip->x,
                    r.trip->y, std::string(r.trip->reason).c_str());
      s += line;
    }
    std::snprintf(line, sizeof line, ", value %.6g, limit %.6g, t = %.3f s)", r.trip->value,
                  r.trip->limit, r.trip->t);
    s += line;
  }
  s += "\n";
  std::snprintf(line, sizeof line, "samples   %ld (%.3f s)\n", r.samples, get("duration_s"));
  s += line;
  if (r.teach) {
    s += "taught    " + r.trajectory_csv.string() + "\n";
  } else {
    std::snprintf(line, sizeof line,
                  "coord     %s, ε = %.6g mm; |e_A| outside ±ε %.2f %% of ticks, engaged %.2f %%\n",
                  std::string(coord::CoordinatorTypeName(r.coordinator)).c_str(), r.epsilon * 1e3,
                  100 * get("frac_outside"), 100 * get("engaged_frac"));
    s += line;
    std::snprintf(line, sizeof line, "max |e_A| x %.3f mm, y %.3f mm, |e_A| %.3f mm\n",
                  get("max_abs_e_a_x_m") * 1e3, get("max_abs_e_a_y_m") * 1e3,
                  get("max_e_a_norm_m") * 1e3);
    s += line;
    std::snprintf(line, sizeof line,
                  "RMS error robot 1: x %.3f mm, y %.3f mm; robot 2: x %.3f mm, y %.3f mm\n",
                  get("rms_e1_x_m") * 1e3, get("rms_e1_y_m") * 1e3, get("rms_e2_x_m") * 1e3,
                  get("rms_e2_y_m") * 1e3);
    s += line;
  }
  std::snprintf(line, sizeof line,
                "loop      %g overruns; wake latency p50 %.1f us, p99 %.1f us, max %.1f us; busy "
                "p50 %.1f us\n",
                get("overruns"), get("latency_us_p50"), get("latency_us_p99"),
                get("latency_us_max"), get("busy_us_p50"));
  s += line;
  return s;
}

std::string FormatStopReason(const CaptureResult& r) {
  if (!r.trip) return {};
  const Trip& trip = *r.trip;
  char line[320];
  std::string s = r.status == session::SessionStatus::kInterrupted ? "interrupted" : "safety stop";
  std::snprintf(line, sizeof line, " at t = %.3f s (tick %ld): %s", trip.t, trip.tick,
                std::string(TripCauseName(trip.cause)).c_str());
  s += line;
  if (trip.cause == TripCause::kInterrupt)
    s += " (" + StopSignalName(static_cast<int>(trip.value)) + ")";
  if (trip.joint >= 0) s += std::string(", ") + daq::JointName(trip.joint);
  if (trip.robot > 0) {
    std::snprintf(line, sizeof line, ", robot %d command at (%.4g, %.4g) m is %s", trip.robot,
                  trip.x, trip.y, std::string(trip.reason).c_str());
    s += line;
  }
  std::snprintf(line, sizeof line, ", value %.6g, limit %.6g; 0 V written, session %s closed",
                trip.value, trip.limit, r.dir.string().c_str());
  s += line;
  if (trip.cause == TripCause::kOverrunBurst) {
    std::snprintf(line, sizeof line,
                  "\nthe control loop missed %.0f deadlines in a row: this machine did not give "
                  "it its time (other load, no real-time priority).",
                  trip.value);
    s += line;
    s += " Remedies: --pace free (the sim only: no deadlines, same result); an idle machine; "
         "real-time priority (run with CAP_SYS_NICE or as root, e.g. under chrt, so that "
         "loop.sched_fifo is granted) and a core of its own (boot with isolcpus=N and set "
         "--set loop.cpu=N)";
  }
  return s;
}

std::string FormatRealtimeProgress(const RealtimeProgress& p) {
  char line[200];
  std::snprintf(line, sizeof line,
                "%.1f / %.1f s, %ld overruns, wake latency p99 %.0f us (last second), max %.0f us",
                p.elapsed_s, p.total_s, p.overruns, p.latency_p99_us, p.latency_max_us);
  return line;
}

}  // namespace fhc::rig
