#include "fhc/ident/run_fit.h"

#include <cstdio>
#include <iostream>
#include <optional>

#include "fhc/cli/options.h"
#include "fhc/config/binder.h"
#include "fhc/experiment/resolve.h"
#include "fhc/experiment/session_config.h"
#include "fhc/ident/fit.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/ident/sim_excitation.h"
#include "fhc/session/session.h"

namespace fhc::ident {
namespace {

const cli::OptionSpec kOptions[] = {
    {"validate", 0, cli::Arg::kRequired, "SESSION2",
     "validate on this second excitation session instead of the last 25 % of SESSION"},
    {"robot", 'r', cli::Arg::kRequired, "1|2|both", "which robot(s) to fit", "both"},
    {"method", 'm', cli::Arg::kRequired, "oe|ee",
     "oe: output error by multiple shooting, initialised by equation error; ee: the "
     "equation-error least squares alone",
     "oe"},
    {"fix", 0, cli::Arg::kRequired, "PARAM=VALUE",
     "hold a parameter at VALUE (SI units); fixing a torque parameter other than k1 frees k1", "",
     true},
    {"free", 0, cli::Arg::kRequired, "PARAM",
     "estimate a parameter that is fixed by default (b1, b2, k1)", "", true},
    {"segment", 0, cli::Arg::kRequired, "S", "shooting segment length in seconds", "0.3"},
    {"robust", 0, cli::Arg::kRequired, "K",
     "Huber loss beyond K noise sigmas (0: plain least squares)", "0"},
    {"threads", 'j', cli::Arg::kRequired, "N", "threads for the Ceres Jacobians", "2"},
    {"out", 'o', cli::Arg::kRequired, "FILE", "plant.yaml to write"},
};

const char* kDescription =
    "Identify each robot's link and drive dynamics from an excitation session (arm "
    "detached): base inertias P1 = p1 + Jr1, p2, p3, Jr2; Coulomb friction tc1, tc2; drive "
    "gain k2 = N*Kt*G/R; back-EMF e1, e2 = Kt*N/G; gear efficiencies eta1, eta2.";

const char* kEpilog =
    "Torque scale: from voltage and angle alone one overall torque scale is not identifiable "
    "(multiplying every inertia, friction and drive gain by the same factor leaves the "
    "volts-to-angles map unchanged). fhc fixes k1, joint 1's drive gain N*Kt*G/R, from the rig "
    "config (motor data sheet, gear ratio, amplifier gain): it is the one torque scale a lab "
    "knows without dismantling the robot, and an error in it rescales all torque parameters "
    "alike, so replay and tuning are unaffected. Viscous friction b1, b2 is also fixed from the "
    "config: it adds to the back-EMF damping k*e (about 0.5 % of it on the lab rig) and is "
    "separable only through the gear's driving/braking asymmetry; --free b1 estimates it "
    "anyway. Rig constants (gear ratios, winding resistance and inductance, sensors, fixed "
    "parameters) come from the "
    "session's resolved config (session.yaml), or the lab defaults for a session without one; "
    "on the sim backend that config is also the truth column of the table. The output-error "
    "fit and the validation integrate the motor currents with that inductance and resistance. "
    "'fhc-fit excitation --out FILE.csv' writes the excitation exercise's cuff trajectory. "
    "Progress per Ceres iteration goes to stderr, the table to stdout.";

cli::OptionTable Table() {
  return cli::OptionTable("fhc-fit", "SESSION --out plant.yaml [options]", kDescription, kOptions,
                          kEpilog);
}

const cli::OptionSpec kExcitationOptions[] = {
    {"rig", 0, cli::Arg::kRequired, "FILE",
     "rig config (default: the shipped configs/rig/sim.yaml)"},
    {"duration", 'd', cli::Arg::kRequired, "S", "length of the excitation in seconds", "20"},
    {"out", 'o', cli::Arg::kRequired, "FILE.csv", "trajectory CSV to write"},
};

cli::OptionTable ExcitationTable() {
  return cli::OptionTable(
      "fhc-fit excitation", "--out FILE.csv [--rig FILE] [--duration S]",
      "Write the identification excitation as a taught cuff trajectory (t, x1d, y1d, x2d, y2d; "
      "s, m) for fhc-capture: per robot the forward kinematics of a per-joint multi-sine "
      "(joint 1 odd, joint 2 even harmonics of 0.1 Hz up to 2 Hz, Schroeder phases, 1 s "
      "fades) around the robot's posture at the arm's rest cuffs, within 0.2 rad of the stops "
      "and below 1.2 / 2.4 rad/s, sampled every 10 ms. Run it with the arm detached "
      "(configs/exercises/excitation.yaml).",
      kExcitationOptions, "");
}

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
  return out;
}

ExitCode RunExcitation(const std::vector<std::string>& argv) {
  const cli::OptionTable table = ExcitationTable();
  const cli::ParsedArgs args = table.Parse(argv);
  if (args.help()) {
    std::cout << table.HelpText();
    return ExitCode::kOk;
  }
  if (args.version()) {
    std::cout << cli::VersionText("fhc-fit") << "\n";
    return ExitCode::kOk;
  }
  if (!args.positionals().empty()) {
    throw cli::UsageError("unexpected argument '" + args.positionals().front() + "'");
  }
  const auto out = args.Get("out");
  if (!out) throw cli::UsageError("--out FILE.csv is required");
  experiment::ConfigSources sources;
  if (auto r = args.Get("rig")) sources.rig_file = *r;
  const model::RigParams rig = experiment::SimRigFor(experiment::ResolveConfig(sources).config);
  ExcitationOptions o = CaptureExcitationOptions();
  if (auto d = args.GetDouble("duration")) {
    if (!(*d >= 4.0 && *d <= 3600.0)) {
      throw cli::UsageError("--duration must be in [4, 3600] s, got " + std::to_string(*d));
    }
    o.duration = *d;
  }
  WriteExcitationCsv(*out, rig, o);
  if (!args.quiet()) std::fprintf(stderr, "fhc-fit: wrote %s\n", out->c_str());
  return ExitCode::kOk;
}

std::string FitHelpText() { return Table().HelpText(); }

ExitCode RunFit(const std::vector<std::string>& argv) {
  if (argv.size() >= 2 && argv[1] == "excitation") {
    std::vector<std::string> rest(argv.begin() + 1, argv.end());
    rest[0] = "fhc-fit excitation";
    return RunExcitation(rest);
  }
  const cli::OptionTable table = Table();
  const cli::ParsedArgs args = table.Parse(argv);
  if (args.help()) {
    std::cout << table.HelpText();
    return ExitCode::kOk;
  }
  if (args.version()) {
    std::cout << cli::VersionText("fhc-fit") << "\n";
    return ExitCode::kOk;
  }
  if (args.positionals().size() != 1) {
    throw cli::UsageError("expected exactly one SESSION, got " +
                          std::to_string(args.positionals().size()));
  }
  const auto out = args.Get("out");
  if (!out) throw cli::UsageError("--out plant.yaml is required");
  FitOptions o;
  const std::string method = args.GetOr("method", "oe");
  if (method == "ee") {
    o.method = Method::kEquationError;
  } else if (method != "oe") {
    throw cli::UsageError("--method: expected oe or ee, got '" + method + "'");
  }
  std::vector<int> robots;
  const std::string which = args.GetOr("robot", "both");
  if (which == "1") {
    robots = {0};
  } else if (which == "2") {
    robots = {1};
  } else if (which == "both") {
    robots = {0, 1};
  } else {
    throw cli::UsageError("--robot: expected 1, 2 or both, got '" + which + "'");
  }
  for (const std::string& fix : args.GetAll("fix")) {
    const auto eq = fix.find('=');
    if (eq == std::string::npos)
      throw cli::UsageError("--fix: expected PARAM=VALUE, got '" + fix + "'");
    const std::string value = fix.substr(eq + 1);
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != value.size()) {
      throw cli::UsageError("--fix " + fix + ": '" + value + "' is not a number");
    }
    o.fix[fix.substr(0, eq)] = v;
  }
  o.free = args.GetAll("free");
  if (auto s = args.GetDouble("segment")) o.oe.segment_seconds = *s;
  if (auto k = args.GetDouble("robust")) o.oe.huber = *k;
  if (auto j = args.GetInt("threads")) o.oe.threads = static_cast<int>(*j);
  if (!(o.oe.segment_seconds >= 0.01)) throw cli::UsageError("--segment must be >= 0.01 s");
  if (!args.quiet()) {
    o.oe.progress = [](const IterationReport& it) {
      std::fprintf(stderr, "fhc-fit: robot %d iteration %d cost %.6g |gradient| %.3g\n",
                   it.robot + 1, it.iteration, it.cost, it.gradient_norm);
    };
  }

  const session::Session train_session = session::ReadSession(args.positionals()[0]);
  std::optional<session::Session> validate_session;
  if (auto v = args.Get("validate")) validate_session = session::ReadSession(*v);
  for (const auto& w : train_session.warnings) cli::PrintWarning("fhc-fit", w);
  const SessionRig session_rig = ReadSessionRig(train_session);
  const model::RigParams& rig = session_rig.rig;
  if (!session_rig.from_config) {
    cli::PrintWarning("fhc-fit", train_session.dir.string() +
                                     " has no resolved config: using the default lab rig's "
                                     "structure and fixed parameters");
  }

  PlantFile plant;
  plant.source_session = train_session.dir.string();
  plant.validation_session =
      validate_session ? validate_session->dir.string() : plant.source_session + " (last 25 %)";
  plant.method = method;
  for (int robot : robots) {
    RobotSeries all = ExtractRobotSeries(train_session.records, robot, false);
    RobotSeries train, held_out;
    if (validate_session) {
      train = std::move(all);
      held_out = ExtractRobotSeries(validate_session->records, robot, false);
    } else {
      const auto split =
          static_cast<std::size_t>(static_cast<double>(all.size()) * (1.0 - o.validation_fraction));
      train = Slice(all, 0, split);
      held_out = Slice(all, split, all.size());
    }
    std::optional<ParamVector> truth;
    if (session_rig.simulated && session_rig.from_config) {
      truth = ParamsOf(model::MakeRobotModel(rig.robot[robot]));
    }
    RobotFit fit = FitRobot(train, held_out, rig, robot, o, truth);
    if (!args.quiet()) std::cout << FormatFitTable(fit) << std::flush;
    plant.robots.push_back(std::move(fit));
  }
  WritePlantFile(*out, plant);
  if (!args.quiet()) std::fprintf(stderr, "fhc-fit: wrote %s\n", out->c_str());
  return ExitCode::kOk;
}

ExitCode RunFit(int argc, char** argv) {
  return RunFit(std::vector<std::string>(argv, argv + argc));
}

}  // namespace fhc::ident
