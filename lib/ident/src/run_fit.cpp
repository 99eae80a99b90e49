#include "fhc/ident/run_fit.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include "fhc/experiment/resolve.h"
#include "fhc/experiment/session_config.h"
#include "fhc/ident/excitation_design.h"
#include "fhc/ident/filter.h"
#include "fhc/ident/fit.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/ident/sim_excitation.h"
#include "fhc/session/session.h"

namespace fhc::ident {
namespace {
SessionLoad LoadOf(const session::Session& s, std::optional<double> last_t);

// ReadSessionRig of a session whose records were streamed (not in `s`): its last time stamp.
SessionRig ReadSessionRig(const session::Session& s, std::optional<double> last_t) {
  SessionRig out;
  out.rig = model::DefaultRigParams();
  experiment::SessionConfig setup;
  try {
    setup = experiment::ReadSessionConfig(s);
  } catch (const Error& e) {
    // The session's own config is at fault (fit takes no overrides): bad data.
    throw Error(ExitCode::kDataError, e.what());
  }
  if (!setup.has_config) return out;
  out.rig = setup.config.sim.rig;  // control period 1 / loop.rate_hz, as captured
  out.from_config = true;
  out.simulated = setup.config.backend == "sim";
  out.load = LoadOf(s, last_t);
  return out;
}
}  // namespace

SessionRig ReadSessionRig(const session::Session& s) {
  return ReadSessionRig(
      s, s.records.empty() ? std::nullopt : std::optional<double>(s.records.back().t));
}

ExcitationOutcome WriteExcitation(const ExcitationRequest& request) {
  experiment::ConfigSources sources;
  if (request.rig_file) sources.rig_file = *request.rig_file;
  const experiment::ResolvedConfig resolved = experiment::ResolveConfig(sources);
  const model::RigParams rig = experiment::SimRigFor(resolved.config);
  const auto& safety = resolved.config.safety;
  ExcitationOutcome outcome;
  outcome.limits =
      LimitsFromConfig(rig, safety.max_joint_speed, safety.joint_margin, safety.max_motor_volts);
  std::array<ParamVector, 2> prior;
  if (request.prior) {
    RequireAcceptedPlant(ReadPlantFile(*request.prior), *request.prior, request.force_prior,
                         "--force");
    for (int r = 0; r < 2; ++r) prior[r] = ParamsOf(LoadPlantModel(*request.prior, rig, r));
    outcome.prior = "plant " + request.prior->string();
  } else {
    for (int r = 0; r < 2; ++r) prior[r] = ParamsOf(model::MakeRobotModel(rig.robot[r]));
    outcome.prior =
        "rig config defaults (" +
        (request.rig_file ? request.rig_file->string() : std::string("configs/rig/sim.yaml")) + ")";
  }
  DesignOptions d;
  d.excitation = request.options;
  d.limits = outcome.limits;
  d.criterion = request.criterion;
  d.time_budget = request.time_budget;
  d.progress = request.progress;
  if (request.optimal) {
    outcome.design = DesignOptimalExcitation(rig, prior, d);
  } else {
    outcome.design.criterion = request.criterion;
    outcome.design.options = request.options;
    outcome.design.options.max_speed = d.limits.max_speed;
    outcome.design.options.limit_margin = d.limits.limit_margin;
    for (int r = 0; r < 2; ++r) {
      RobotExcitationDesign& rd = outcome.design.robots[r];
      rd.hand = rd.designed = EvaluateExcitation(rig, prior[r], r, outcome.design.options, d);
      if (!rd.hand.feasible) throw Error(ExitCode::kConfig, "excitation: " + rd.hand.infeasible);
      for (int j = 0; j < 2; ++j)
        rd.weight[j].assign(static_cast<std::size_t>(HarmonicCount(outcome.design.options, j)),
                            1.0);
    }
  }
  WriteExcitationCsv(
      request.out, rig, outcome.design.options, 0.01,
      ExcitationHeader(outcome.design, request.optimal, outcome.prior, outcome.limits));
  return outcome;
}

namespace {

namespace fs = std::filesystem;

// `inner` is `dir` or lies below it (both made absolute; neither need exist).
bool IsWithin(const fs::path& inner, const fs::path& dir) {
  const fs::path rel = fs::weakly_canonical(inner).lexically_relative(fs::weakly_canonical(dir));
  return !rel.empty() && *rel.begin() != "..";
}

// The session's load from its config: the arm as the sim ran it (sim.rig and the exercise
// must both attach it) and every load event before the last record (at `last_t`; none
// without records).
SessionLoad LoadOf(const session::Session& s, std::optional<double> last_t) {
  SessionLoad load;
  experiment::SessionConfig setup;
  try {
    setup = experiment::ReadSessionConfig(s);
  } catch (const Error& e) {
    throw Error(ExitCode::kDataError, e.what());
  }
  if (!setup.has_config || !last_t) return load;
  const model::RigParams run = experiment::SimRigFor(setup.config);
  load.known = true;
  load.arm_attached = run.arm_attached;
  for (const model::LoadEvent& e : run.load_events) {
    if (e.time <= *last_t) load.load_event_times.push_back(e.time);
  }
  return load;
}

// A session read a chunk at a time into the series of the robots fitted: `session` has the
// directory, metadata and warnings but no records (a session is never held whole: 40 bytes
// per row and robot instead of a TickRecord's ~470).
struct StreamedSession {
  session::Session session;
  std::vector<RobotSeries> series;  ///< one per robot asked for, in that order
  std::optional<double> last_t;     ///< time of the last record (none: no records)
};

StreamedSession ReadRobots(const fs::path& dir, const std::vector<int>& robots) {
  session::SampleReader reader(dir);
  RobotSeriesBuilder builder(robots, false, reader.ExpectedRows());
  constexpr std::size_t kChunk = 1024;
  const std::unique_ptr<session::TickRecord[]> chunk(new session::TickRecord[kChunk]);
  while (const std::size_t n = reader.Read({chunk.get(), kChunk})) builder.Add({chunk.get(), n});
  StreamedSession out;
  out.session.dir = dir;
  out.session.truncated_last_row = reader.truncated_last_row();
  out.session.warnings = reader.warnings();
  out.session.metadata = reader.TakeMetadata();
  if (reader.rows() > 0) out.last_t = reader.last_t();
  out.series = builder.Finish();
  return out;
}

struct RobotData {
  RobotSeries train, held_out;
  /// Session times [s] of the held-out part when it was split off the session.
  double held_from = 0.0, held_to = 0.0;
};

// A 0.3 s window moves when a joint's low-passed angle (20 Hz) spans at least this in it:
// 10 mrad is 50× the sensor noise σ (a held joint's filtered quantisation flicker spans
// ~1 mrad), and an excitation sweeps ~0.3 rad per window.
constexpr double kMovingSpan = 0.01;   // [rad]
constexpr double kMovingWindow = 0.3;  // [s]

// Where to split a session into training and held-out data: at 1 − fraction of its moving
// samples (the samples of moving windows), so that a session that ends by holding still
// keeps motion to validate on; the held-out part ends 1 s after the last moving window (a
// long hold would make the free-run RMS an average over stillness the model predicts
// trivially). A robot that never moves (fitted with --force) splits at 1 − fraction of its
// samples.
std::pair<std::size_t, std::size_t> MotionSplit(const RobotSeries& s, double fraction) {
  const std::size_t n = s.size();
  const double h = s.period;
  const auto window =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::round(kMovingWindow / h)));
  const std::size_t windows = (n + window - 1) / window;
  std::vector<char> moving(windows, 0);
  {
    std::vector<double> x(n);
    for (int j = 0; j < 2; ++j) {
      for (std::size_t k = 0; k < n; ++k) x[k] = s.q[k](j);
      const std::vector<double> qf = ZeroPhaseLowPass(x, 20.0, 1.0 / h);
      for (std::size_t w = 0; w < windows; ++w) {
        const auto b = qf.begin() + static_cast<std::ptrdiff_t>(w * window);
        const auto e = qf.begin() + static_cast<std::ptrdiff_t>(std::min(n, (w + 1) * window));
        const auto [lo, hi] = std::minmax_element(b, e);
        if (*hi - *lo >= kMovingSpan) moving[w] = 1;
      }
    }
  }
  std::size_t total = 0;
  for (std::size_t w = 0; w < windows; ++w) {
    if (moving[w]) total += std::min(n, (w + 1) * window) - w * window;
  }
  if (total == 0) {
    return {static_cast<std::size_t>(static_cast<double>(n) * (1.0 - fraction)), n};
  }
  const auto target =
      static_cast<std::size_t>(std::ceil(static_cast<double>(total) * (1.0 - fraction)));
  std::size_t split = n, last_end = 0, seen = 0;
  for (std::size_t w = 0; w < windows; ++w) {
    if (!moving[w]) continue;
    const std::size_t b = w * window, e = std::min(n, (w + 1) * window);
    if (seen < target && seen + (e - b) >= target) split = b + (target - seen);
    seen += e - b;
    last_end = e;
  }
  const std::size_t end = std::min(n, last_end + static_cast<std::size_t>(std::round(1.0 / h)));
  return {std::min(split, end), end};
}

// The training and held-out series of one robot: the whole session and the validation
// session's, or the session split by MotionSplit. Moves out of `all`.
RobotData SplitRobot(RobotSeries& all, RobotSeries* validation, const FitOptions& o) {
  RobotData d;
  if (validation != nullptr) {
    d.train = std::move(all);
    d.held_out = std::move(*validation);
  } else {
    const auto [split, end] = MotionSplit(all, o.validation_fraction);
    d.held_from = all.t0 + all.period * static_cast<double>(split);
    d.held_to = all.t0 + all.period * static_cast<double>(end);
    all.q.resize(end);
    all.u.resize(end);
    d.held_out = SplitOff(all, split);
    d.train = std::move(all);
  }
  return d;
}

// " (last 25 % of the motion: robot 1 t = 15 to 20 s, ...)" for a split session.
std::string HeldOutNote(const std::vector<RobotData>& data, const FitOptions& o) {
  std::ostringstream note;
  note.precision(6);
  note << " (last " << 100.0 * o.validation_fraction << " % of the motion:";
  for (std::size_t i = 0; i < data.size(); ++i) {
    note << (i > 0 ? "," : "") << " robot " << data[i].train.robot + 1
         << " t = " << data[i].held_from << " to " << data[i].held_to << " s";
  }
  note << ")";
  return note.str();
}

// Stacked sessions must join without a jump: each must start where the previous one ended
// (within 0.01 rad per joint, ~30 counts), as excitation sessions do (at rest at the posture
// of the arm's rest cuffs).
void RequireContinuous(const std::vector<RobotSeries>& parts,
                       const std::vector<const session::Session*>& sessions, std::size_t seg) {
  for (std::size_t i = 1; i < parts.size(); ++i) {
    // Where Stacked joins them: part i from sample (size mod seg) unless it is the last.
    const std::size_t first = i + 1 == parts.size() ? 0 : parts[i].size() % seg;
    const model::Vector2 gap = parts[i].q[first] - parts[i - 1].q.back();
    if (gap.cwiseAbs().maxCoeff() > 0.01) {
      std::ostringstream msg;
      msg << sessions[i]->dir.string() << " starts " << gap.cwiseAbs().maxCoeff()
          << " rad away from where " << sessions[i - 1]->dir.string() << " ended (robot "
          << parts[i].robot + 1
          << "): sessions fitted together must each start where the previous one ended "
             "(excitation sessions start and end at rest at the same posture)";
      throw Error(ExitCode::kDataError, msg.str());
    }
  }
}

// Sessions fitted together must come from one rig: the same structure and fixed parameters,
// and on the sim the same truth.
void RequireSameRig(const SessionRig& a, const SessionRig& b, const std::string& name) {
  for (int r = 0; r < 2; ++r) {
    const RobotStructure sa = StructureOf(a.rig.robot[r]), sb = StructureOf(b.rig.robot[r]);
    const bool same_structure = sa.gear_ratio == sb.gear_ratio && sa.resistance == sb.resistance &&
                                sa.inductance == sb.inductance &&
                                sa.voltage_limit == sb.voltage_limit;
    const bool same_params = ParamsOf(model::MakeRobotModel(a.rig.robot[r])) ==
                             ParamsOf(model::MakeRobotModel(b.rig.robot[r]));
    if (!same_structure || !same_params || a.rig.control_period != b.rig.control_period ||
        a.simulated != b.simulated) {
      throw Error(ExitCode::kDataError,
                  name + " ran on another rig than the first session (robot " +
                      std::to_string(r + 1) +
                      "'s config differs): fit several sessions only of one rig");
    }
  }
}

std::string Joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : "; ") + s;
  return out;
}

}  // namespace

// Every part but the last loses its first (size mod seg) samples, so that no segment of the
// output-error fit spans two sessions (its segments start every `seg` samples from 0,
// output_error.cpp) and the data stay continuous across each junction (an excitation starts and
// ends at rest at the same posture, RequireContinuous): the equation-error start and the
// segments' initial states are filtered across the junctions, which a jump would corrupt.
RobotSeries StackExperiments(const std::vector<RobotSeries>& parts, std::size_t seg) {
  if (parts.empty() || seg == 0) {
    throw Error(ExitCode::kSoftware, "StackExperiments: no parts or a zero segment length");
  }
  RobotSeries out = parts.front();
  out.q.clear();
  out.u.clear();
  out.q_true.clear();
  const bool truth = std::all_of(parts.begin(), parts.end(),
                                 [](const RobotSeries& p) { return !p.q_true.empty(); });
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const RobotSeries& p = parts[i];
    const auto skip = static_cast<std::ptrdiff_t>(i + 1 == parts.size() ? 0 : p.size() % seg);
    out.q.insert(out.q.end(), p.q.begin() + skip, p.q.end());
    out.u.insert(out.u.end(), p.u.begin() + skip, p.u.end());
    if (truth) out.q_true.insert(out.q_true.end(), p.q_true.begin() + skip, p.q_true.end());
  }
  return out;
}

void CheckFitOutput(const FitRequest& request) {
  const fs::path& out = request.out;
  std::vector<fs::path> inputs = {request.session};
  inputs.insert(inputs.end(), request.more_sessions.begin(), request.more_sessions.end());
  if (request.validate) inputs.push_back(*request.validate);
  for (const fs::path& in : inputs) {
    if (IsWithin(out, in)) {
      throw Error(ExitCode::kUsage, "--out " + out.string() + " is inside the input session " +
                                        in.string() + "; write the plant outside it");
    }
  }
  if (fs::exists(out) && !request.force) {
    throw Error(ExitCode::kCantCreate, out.string() + " exists (use --force to overwrite it)");
  }
  if (fs::is_directory(out)) {
    throw Error(ExitCode::kCantCreate, out.string() + " is a directory, not a plant file");
  }
}

namespace {

// Each requested robot's training and held-out series: the one session split, or (several
// sessions) every session but the last trained on whole and the last split (or whole with
// --validate), stacked. Every part is gated on its own before the fit; the problems found go
// to `reasons`, prefixed with the session they concern when there are several.
std::vector<RobotData> GatedRobotData(const FitRequest& request, const FitOptions& o,
                                      StreamedSession& train,
                                      std::optional<StreamedSession>& validation,
                                      std::vector<StreamedSession>& more,
                                      const SessionRig& session_rig,
                                      const std::vector<SessionLoad>& more_load, std::size_t seg,
                                      std::vector<std::string>& reasons) {
  const model::RigParams& rig = session_rig.rig;
  std::vector<RobotData> data;
  for (std::size_t i = 0; i < request.robots.size(); ++i) {
    if (more.empty()) {
      data.push_back(SplitRobot(train.series[i], validation ? &validation->series[i] : nullptr, o));
      for (std::string& p : PreFitProblems(data.back().train, rig, session_rig.load, request.gate))
        reasons.push_back(std::move(p));
    } else {
      std::vector<RobotSeries> parts;
      std::vector<const session::Session*> all = {&train.session};
      for (const StreamedSession& m : more) all.push_back(&m.session);
      RobotData d;
      for (std::size_t k = 0; k < all.size(); ++k) {
        RobotSeries& whole = k == 0 ? train.series[i] : more[k - 1].series[i];
        RobotSeries part;
        if (k + 1 == all.size()) {
          RobotData split = SplitRobot(whole, validation ? &validation->series[i] : nullptr, o);
          part = std::move(split.train);
          d.held_out = std::move(split.held_out);
          d.held_from = split.held_from;
          d.held_to = split.held_to;
        } else {
          part = std::move(whole);
        }
        const SessionLoad& load = k == 0 ? session_rig.load : more_load[k - 1];
        for (std::string& p : PreFitProblems(part, rig, load, request.gate))
          reasons.push_back(all[k]->dir.string() + ": " + p);
        parts.push_back(std::move(part));
      }
      RequireContinuous(parts, all, seg);
      d.train = StackExperiments(parts, seg);
      data.push_back(std::move(d));
    }
    if (validation) {
      for (std::string& p :
           PreFitProblems(data.back().held_out, rig,
                          LoadOf(validation->session, validation->last_t), request.gate))
        reasons.push_back("validation session: " + p);
    }
  }
  return data;
}

}  // namespace

FitOutcome FitPlant(const FitRequest& request, const FitHooks& hooks) {
  FitOptions o = request.options;
  // The regressor's condition number is the gate's excitation measure.
  o.ee.max_condition = std::min(o.ee.max_condition, request.gate.max_condition);
  auto warn = [&](const std::string& text) {
    if (hooks.warning) hooks.warning(text);
  };
  CheckFitOutput(request);
  StreamedSession train = ReadRobots(request.session, request.robots);
  std::optional<StreamedSession> validation;
  if (request.validate) validation = ReadRobots(*request.validate, request.robots);
  const session::Session& train_session = train.session;
  for (const auto& w : train_session.warnings) warn(w);
  const SessionRig session_rig = ReadSessionRig(train_session, train.last_t);
  const model::RigParams& rig = session_rig.rig;
  if (!session_rig.from_config) {
    warn(train_session.dir.string() +
         " has no resolved config: using the default lab rig's "
         "structure and fixed parameters");
  }

  // Multi-experiment: the further sessions, checked to be of the same rig.
  std::vector<StreamedSession> more;
  std::vector<SessionLoad> more_load;
  for (const fs::path& p : request.more_sessions) {
    more.push_back(ReadRobots(p, request.robots));
    for (const auto& w : more.back().session.warnings) warn(w);
    const SessionRig other = ReadSessionRig(more.back().session, more.back().last_t);
    RequireSameRig(session_rig, other, more.back().session.dir.string());
    more_load.push_back(other.load);
  }
  const auto seg = static_cast<std::size_t>(
      std::max(2.0, std::round(o.oe.segment_seconds / rig.control_period)));

  // The gate before the fit, on every robot at once, so one refusal names every reason.
  FitOutcome outcome;
  std::vector<RobotData> data = GatedRobotData(request, o, train, validation, more, session_rig,
                                               more_load, seg, outcome.reasons);
  if (!outcome.reasons.empty() && !request.force) {
    throw Error(ExitCode::kDataError, train_session.dir.string() +
                                          " cannot identify the model: " + Joined(outcome.reasons) +
                                          ". Remedy: " + kExcitationRemedy +
                                          " (--force fits anyway and marks the plant rejected)");
  }

  PlantFile plant;
  plant.source_session = train_session.dir.string();
  for (const StreamedSession& m : more) plant.source_session += ", " + m.session.dir.string();
  plant.validation_session =
      validation ? validation->session.dir.string()
                 : (more.empty() ? train_session.dir.string() : more.back().session.dir.string()) +
                       HeldOutNote(data, o);
  plant.method = request.method;
  for (std::size_t i = 0; i < request.robots.size(); ++i) {
    const int robot = request.robots[i];
    std::optional<ParamVector> truth;
    if (session_rig.simulated && session_rig.from_config) {
      truth = ParamsOf(model::MakeRobotModel(rig.robot[robot]));
    }
    RobotFit fit = FitRobot(data[i].train, data[i].held_out, rig, robot, o, truth);
    fit.problems = PostFitProblems(fit, rig.robot[robot].geometry, request.gate);
    if (request.target_sigma > 0.0) {
      fit.projection = ProjectSigma(fit, request.target_sigma, 1 + static_cast<int>(more.size()));
    }
    for (const std::string& p : fit.problems) outcome.reasons.push_back(p);
    if (hooks.robot_done) hooks.robot_done(fit);
    plant.robots.push_back(std::move(fit));
  }
  outcome.accepted = outcome.reasons.empty();
  plant.verdict = outcome.accepted ? "accepted" : "rejected";
  plant.reasons = outcome.reasons;
  if (outcome.accepted || request.force) {
    WritePlantFile(request.out, plant);
    outcome.written = true;
  }
  return outcome;
}

}  // namespace fhc::ident
