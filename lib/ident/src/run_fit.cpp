#include "fhc/ident/run_fit.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>

#include "fhc/experiment/resolve.h"
#include "fhc/experiment/session_config.h"
#include "fhc/ident/excitation_design.h"
#include "fhc/ident/fit.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/ident/sim_excitation.h"
#include "fhc/session/session.h"

namespace fhc::ident {
namespace {
SessionLoad LoadOf(const session::Session& s);
}  // namespace

SessionRig ReadSessionRig(const session::Session& s) {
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
  out.load = LoadOf(s);
  return out;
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
// must both attach it) and every load event before the last record.
SessionLoad LoadOf(const session::Session& s) {
  SessionLoad load;
  experiment::SessionConfig setup;
  try {
    setup = experiment::ReadSessionConfig(s);
  } catch (const Error& e) {
    throw Error(ExitCode::kDataError, e.what());
  }
  if (!setup.has_config || s.records.empty()) return load;
  const model::RigParams run = experiment::SimRigFor(setup.config);
  load.known = true;
  load.arm_attached = run.arm_attached;
  for (const model::LoadEvent& e : run.load_events) {
    if (e.time <= s.records.back().t) load.load_event_times.push_back(e.time);
  }
  return load;
}

struct RobotData {
  RobotSeries train, held_out;
};

// The training and held-out series of `robot`: the whole session and the validation session,
// or the session split at 1 − validation_fraction.
RobotData SplitRobot(const session::Session& train_session,
                     const std::optional<session::Session>& validate_session, int robot,
                     const FitOptions& o) {
  RobotSeries all = ExtractRobotSeries(train_session.records, robot, false);
  RobotData d;
  if (validate_session) {
    d.train = std::move(all);
    d.held_out = ExtractRobotSeries(validate_session->records, robot, false);
  } else {
    const auto split =
        static_cast<std::size_t>(static_cast<double>(all.size()) * (1.0 - o.validation_fraction));
    d.train = Slice(all, 0, split);
    d.held_out = Slice(all, split, all.size());
  }
  return d;
}

// Multi-experiment: the training series of several sessions one after the other. Every part
// but the last loses its first (size mod seg) samples, so that no segment of the output-error
// fit spans two sessions (its segments start every `seg` samples from 0, output_error.cpp)
// and the data stay continuous across each junction (an excitation starts and ends at rest at
// the same posture, RequireContinuous): the equation-error start and the segments' initial
// states are filtered across the junctions, which a jump in the angles would corrupt.
RobotSeries Stacked(const std::vector<RobotSeries>& parts, std::size_t seg) {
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

FitOutcome FitPlant(const FitRequest& request, const FitHooks& hooks) {
  FitOptions o = request.options;
  // The regressor's condition number is the gate's excitation measure.
  o.ee.max_condition = std::min(o.ee.max_condition, request.gate.max_condition);
  auto warn = [&](const std::string& text) {
    if (hooks.warning) hooks.warning(text);
  };
  CheckFitOutput(request);
  const session::Session train_session = session::ReadSession(request.session);
  std::optional<session::Session> validate_session;
  if (request.validate) validate_session = session::ReadSession(*request.validate);
  for (const auto& w : train_session.warnings) warn(w);
  const SessionRig session_rig = ReadSessionRig(train_session);
  const model::RigParams& rig = session_rig.rig;
  if (!session_rig.from_config) {
    warn(train_session.dir.string() +
         " has no resolved config: using the default lab rig's "
         "structure and fixed parameters");
  }

  // Multi-experiment: the further sessions, checked to be of the same rig.
  std::vector<session::Session> more;
  std::vector<SessionLoad> more_load;
  for (const fs::path& p : request.more_sessions) {
    more.push_back(session::ReadSession(p));
    for (const auto& w : more.back().warnings) warn(w);
    const SessionRig other = ReadSessionRig(more.back());
    RequireSameRig(session_rig, other, more.back().dir.string());
    more_load.push_back(other.load);
  }
  const auto seg = static_cast<std::size_t>(
      std::max(2.0, std::round(o.oe.segment_seconds / rig.control_period)));

  // The gate before the fit, on every robot at once, so one refusal names every reason.
  std::vector<RobotData> data;
  FitOutcome outcome;
  for (int robot : request.robots) {
    if (more.empty()) {
      data.push_back(SplitRobot(train_session, validate_session, robot, o));
      for (std::string& p : PreFitProblems(data.back().train, rig, session_rig.load, request.gate))
        outcome.reasons.push_back(std::move(p));
    } else {
      // Every session but the last is trained on whole; the last one is split (or whole
      // with --validate). Each is gated on its own.
      std::vector<RobotSeries> parts;
      std::vector<const session::Session*> all = {&train_session};
      for (const session::Session& m : more) all.push_back(&m);
      RobotData d;
      for (std::size_t i = 0; i < all.size(); ++i) {
        const bool last = i + 1 == all.size();
        RobotSeries part;
        if (last) {
          RobotData split = SplitRobot(*all[i], validate_session, robot, o);
          part = std::move(split.train);
          d.held_out = std::move(split.held_out);
        } else {
          part = ExtractRobotSeries(all[i]->records, robot, false);
        }
        const SessionLoad& load = i == 0 ? session_rig.load : more_load[i - 1];
        for (std::string& p : PreFitProblems(part, rig, load, request.gate))
          outcome.reasons.push_back(all[i]->dir.string() + ": " + p);
        parts.push_back(std::move(part));
      }
      RequireContinuous(parts, all, seg);
      d.train = Stacked(parts, seg);
      data.push_back(std::move(d));
    }
    if (validate_session) {
      for (std::string& p :
           PreFitProblems(data.back().held_out, rig, LoadOf(*validate_session), request.gate))
        outcome.reasons.push_back("validation session: " + p);
    }
  }
  if (!outcome.reasons.empty() && !request.force) {
    throw Error(ExitCode::kDataError, train_session.dir.string() +
                                          " cannot identify the model: " + Joined(outcome.reasons) +
                                          ". Remedy: " + kExcitationRemedy +
                                          " (--force fits anyway and marks the plant rejected)");
  }

  PlantFile plant;
  plant.source_session = train_session.dir.string();
  for (const session::Session& m : more) plant.source_session += ", " + m.dir.string();
  plant.validation_session =
      validate_session
          ? validate_session->dir.string()
          : (more.empty() ? train_session.dir.string() : more.back().dir.string()) + " (last 25 %)";
  plant.method = request.method;
  for (std::size_t i = 0; i < request.robots.size(); ++i) {
    const int robot = request.robots[i];
    std::optional<ParamVector> truth;
    if (session_rig.simulated && session_rig.from_config) {
      truth = ParamsOf(model::MakeRobotModel(rig.robot[robot]));
    }
    RobotFit fit = FitRobot(data[i].train, data[i].held_out, rig, robot, o, truth);
    fit.problems = PostFitProblems(fit, rig.robot[robot].geometry, request.gate);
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
