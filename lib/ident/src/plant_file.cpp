#include "fhc/ident/plant_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include "estimate_yaml.h"
#include "fhc/config/binder.h"
#include "fhc/core/atomic_file.h"
#include "fhc/core/paths.h"
#include "fhc/core/status.h"

namespace fhc::ident {
namespace {

// Version 2 added structure.inductance: the fit integrates the motor currents.
constexpr int kVersion = 2;

YAML::Node Pair(const std::array<double, 2>& a) {
  YAML::Node n(YAML::NodeType::Sequence);
  n.SetStyle(YAML::EmitterStyle::Flow);
  n.push_back(a[0]);
  n.push_back(a[1]);
  return n;
}

YAML::Node StructureNode(const RobotStructure& s) {
  YAML::Node n;
  n["gear_ratio"] = Pair(s.gear_ratio);
  n["resistance"] = Pair(s.resistance);
  n["inductance"] = Pair(s.inductance);
  n["voltage_limit"] = Pair(s.voltage_limit);
  n["current_smoothing"] = Pair(s.current_smoothing);
  n["speed_smoothing"] = Pair(s.speed_smoothing);
  n["friction_smoothing"] = Pair(s.friction_smoothing);
  return n;
}

[[noreturn]] void Bad(const std::filesystem::path& path, const std::string& key,
                      const std::string& what) {
  throw Error(ExitCode::kDataError, path.string() + ": " + key + ": " + what);
}

// The file and the node's line ("plant.yaml:12"), for messages a user can jump to.
std::filesystem::path At(const std::filesystem::path& path, const YAML::Node& n) {
  const YAML::Mark mark = n.Mark();
  if (mark.is_null()) return path;
  return path.string() + ":" + std::to_string(mark.line + 1);
}

YAML::Node Require(const YAML::Node& parent, const std::string& key,
                   const std::filesystem::path& path, const std::string& where) {
  if (!parent.IsMap()) {
    Bad(At(path, parent), where.empty() ? std::string("the document") : where,
        "must be a mapping of keys");
  }
  const YAML::Node n = parent[key];
  if (!n) Bad(At(path, parent), where + key, "missing");
  return n;
}

double Number(const YAML::Node& n, const std::filesystem::path& path, const std::string& key) {
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    Bad(At(path, n), key, "not a number");
  }
  if (!std::isfinite(v)) Bad(At(path, n), key, "not finite");
  return v;
}

std::array<double, 2> ReadPair(const YAML::Node& n, const std::filesystem::path& path,
                               const std::string& key) {
  if (!n.IsSequence() || n.size() != 2) Bad(path, key, "must be a list of 2 numbers");
  return {Number(n[0], path, key + "[0]"), Number(n[1], path, key + "[1]")};
}

// verdict / reasons: optional (files written before the quality gate have neither), but
// when present they must be well formed.
void ReadVerdict(const YAML::Node& root, const std::filesystem::path& path, PlantFile& plant) {
  if (const YAML::Node v = root["verdict"]) {
    plant.verdict = v.IsScalar() ? v.Scalar() : std::string();
    if (plant.verdict != "accepted" && plant.verdict != "rejected") {
      Bad(path, "verdict", "must be accepted or rejected");
    }
  }
  if (const YAML::Node r = root["reasons"]) {
    if (!r.IsSequence()) Bad(path, "reasons", "must be a list of strings");
    for (const YAML::Node& reason : r) {
      if (!reason.IsScalar()) Bad(path, "reasons", "must be a list of strings");
      plant.reasons.push_back(reason.Scalar());
    }
  }
}

}  // namespace

void RequireAcceptedPlant(const PlantFile& plant, const std::filesystem::path& path, bool force,
                          const std::string& force_option) {
  if (plant.verdict != "rejected" || force) return;
  std::string why;
  for (const std::string& r : plant.reasons) why += "; " + r;
  throw Error(ExitCode::kDataError, path.string() + ": fhc-fit rejected this plant" + why +
                                        ". Refit on an excitation session, or pass " +
                                        force_option + " to use it anyway");
}

namespace {

// robots.robotN.parameters: every parameter's value, σ, unit, fixed and at-bound flags.
YAML::Node ParametersNode(const RobotFit& f) {
  YAML::Node params;
  for (int p = 0; p < kNumParams; ++p) {
    const ParamInfo& info = ParamTable()[p];
    // A σ that was never computed (equation error) or whose covariance failed is written
    // as unavailable.
    std::optional<double> sigma;
    if (f.fixed[p]) {
      sigma = 0.0;
    } else if (std::isfinite(f.sigma[p]) && f.oe && f.oe->covariance_ok) {
      sigma = f.sigma[p];
    }
    YAML::Node e = detail::EstimateNode(f.estimate[p], sigma, "unavailable", info.unit);
    e["fixed"] = static_cast<bool>(f.fixed[p]);
    e["at_bound"] = static_cast<bool>(f.at_bound[p]);
    if (f.truth) e["truth"] = (*f.truth)[p];
    params[std::string(info.name)] = e;
  }
  return params;
}

// robots.robotN.fit.segments: what the output-error fit used and skipped.
YAML::Node SegmentsNode(const SegmentUse& u) {
  YAML::Node seg;
  seg["length"] = u.segment_seconds;
  seg["total"] = u.total;
  seg["used"] = u.used;
  seg["skipped_uninformative"] = u.uninformative;
  seg["skipped_by_cap"] = u.capped;
  seg["seconds_total"] = u.seconds_total;
  seg["seconds_used"] = u.seconds_used;
  seg["seconds_uninformative"] = u.seconds_uninformative;
  seg["seconds_skipped_by_cap"] = u.seconds_capped;
  seg["min_information"] = u.min_information;
  seg["max_segments"] = u.max_segments;
  if (u.measured) {
    seg["information_used"] = u.information_used;
  } else {
    seg["information_used"] = "not ranked (singular information matrix)";
  }
  return seg;
}

// robots.robotN.fit: the fit's figures of merit and the held-out validation.
YAML::Node FitNode(const RobotFit& f) {
  YAML::Node fit;
  fit["condition_number"] = f.ee.condition_number;
  fit["equation_error_rms_volts"] = Pair(f.ee.residual_rms);
  if (f.oe) {
    fit["residual_rms"] = f.oe->residual_rms;
    fit["residual_variance"] = f.oe->residual_variance;
    fit["iterations"] = f.oe->iterations;
    fit["segments"] = SegmentsNode(f.oe->segments);
  }
  if (f.projection) {
    const SigmaProjection& p = *f.projection;
    YAML::Node n;
    n["note"] =
        "a projection from this fit's sigma (sigma ~ 1/sqrt(recorded seconds)), not a "
        "measurement";
    n["target_relative_sigma"] = p.target;
    n["worst_relative_sigma"] = p.worst;
    n["worst_parameter"] = std::string(ParamTable()[p.worst_param].name);
    n["seconds_used"] = p.seconds_used;
    n["sessions"] = p.sessions;
    n["seconds_needed"] = p.seconds_needed;
    n["sessions_needed"] = p.sessions_needed;
    n["segments_needed"] = p.segments_needed;
    fit["projection"] = n;
  }
  const ValidationReport& v = f.validation;
  fit["noise_floor"] = v.noise_floor;
  fit["noise_floor_mm"] = v.noise_floor_mm;
  fit["free_run_rms"] = v.free_run_rms;
  fit["free_run_rms_mm"] = v.free_run_rms_mm;
  fit["free_run_window"] = v.window;
  fit["nrmse_fit_percent"] = Pair(v.nrmse_fit_percent);
  return fit;
}

}  // namespace

void WritePlantFile(const std::filesystem::path& path, const PlantFile& plant) {
  YAML::Node root;
  root["fhc_plant"] = kVersion;
  root["source_session"] = plant.source_session;
  root["validation_session"] = plant.validation_session;
  root["method"] = plant.method;
  // A plant written without the gate's verdict (an empty one) carries none.
  if (!plant.verdict.empty()) {
    root["verdict"] = plant.verdict;
    YAML::Node reasons(YAML::NodeType::Sequence);
    for (const std::string& r : plant.reasons) reasons.push_back(r);
    root["reasons"] = reasons;
  }
  root["torque_scale"] =
      "one overall torque scale is not identifiable from volts and angles; the fixed "
      "parameters (fixed: true) come from the rig config, k1 = N*Kt*G/R by default";
  for (const RobotFit& f : plant.robots) {
    YAML::Node r;
    r["parameters"] = ParametersNode(f);
    r["structure"] = StructureNode(f.structure);
    YAML::Node corr(YAML::NodeType::Sequence);
    for (const Correlation& c : f.correlations) {
      YAML::Node e;
      e["a"] = std::string(ParamTable()[c.a].name);
      e["b"] = std::string(ParamTable()[c.b].name);
      e["r"] = c.r;
      corr.push_back(e);
    }
    r["correlations"] = corr;
    r["fit"] = FitNode(f);
    root["robots"]["robot" + std::to_string(f.robot + 1)] = r;
  }
  YAML::Emitter emitter;
  emitter.SetDoublePrecision(17);
  emitter << root;
  WriteFileAtomically(path,
                      std::string("# fhc-fit plant model (SI units); see "
                                  "lib/ident/include/fhc/ident/plant_file.h\n") +
                          emitter.c_str() + "\n",
                      ExitCode::kCantCreate);
}

namespace {

// robots.robotN.parameters: value, σ ("unavailable" reads as NaN), fixed, at_bound, truth.
void ReadParameters(const YAML::Node& r, const std::filesystem::path& path,
                    const std::string& where, RobotFit& f) {
  const YAML::Node params = Require(r, "parameters", path, where);
  for (int p = 0; p < kNumParams; ++p) {
    const std::string name(ParamTable()[p].name);
    const YAML::Node e = Require(params, name, path, where + "parameters.");
    const std::string key = where + "parameters." + name;
    f.estimate[p] = Number(Require(e, "value", path, key + "."), path, key + ".value");
    const YAML::Node sigma = Require(e, "sigma", path, key + ".");
    if (sigma.IsScalar() && sigma.Scalar() == "unavailable") {
      f.sigma[p] = std::numeric_limits<double>::quiet_NaN();
    } else {
      f.sigma[p] = Number(sigma, path, key + ".sigma");
    }
    f.fixed[p] = e["fixed"] && e["fixed"].as<bool>();
    f.at_bound[p] = e["at_bound"] && e["at_bound"].as<bool>();
    if (const YAML::Node t = e["truth"]) {
      if (!f.truth) f.truth = ParamVector{};
      (*f.truth)[p] = Number(t, path, key + ".truth");
    } else if (p > 0 && f.truth) {
      Bad(path, key + ".truth", "missing (the other parameters have one)");
    }
    const ParamInfo& info = ParamTable()[p];
    if (!(f.estimate[p] >= info.lower && f.estimate[p] <= info.upper)) {
      Bad(path, key + ".value", "outside the physical range of " + name);
    }
  }
}

// robots.robotN.structure: the drive constants the fit did not estimate.
void ReadStructure(const YAML::Node& r, const std::filesystem::path& path, const std::string& where,
                   RobotFit& f) {
  const YAML::Node s = Require(r, "structure", path, where);
  const std::string sk = where + "structure.";
  f.structure.gear_ratio = ReadPair(Require(s, "gear_ratio", path, sk), path, sk + "gear_ratio");
  f.structure.resistance = ReadPair(Require(s, "resistance", path, sk), path, sk + "resistance");
  f.structure.inductance = ReadPair(Require(s, "inductance", path, sk), path, sk + "inductance");
  for (int j = 0; j < 2; ++j) {
    if (f.structure.inductance[j] < 0.0) Bad(path, sk + "inductance", "must be >= 0 H");
  }
  f.structure.voltage_limit =
      ReadPair(Require(s, "voltage_limit", path, sk), path, sk + "voltage_limit");
  f.structure.current_smoothing =
      ReadPair(Require(s, "current_smoothing", path, sk), path, sk + "current_smoothing");
  f.structure.speed_smoothing =
      ReadPair(Require(s, "speed_smoothing", path, sk), path, sk + "speed_smoothing");
  f.structure.friction_smoothing =
      ReadPair(Require(s, "friction_smoothing", path, sk), path, sk + "friction_smoothing");
}

// robots.robotN.fit and .correlations: the diagnostics, optional.
void ReadDiagnostics(const YAML::Node& r, RobotFit& f) {
  if (const YAML::Node fit = r["fit"]) {
    if (fit["condition_number"]) f.ee.condition_number = fit["condition_number"].as<double>();
    if (fit["noise_floor"]) f.validation.noise_floor = fit["noise_floor"].as<double>();
    if (fit["free_run_rms"]) f.validation.free_run_rms = fit["free_run_rms"].as<double>();
    if (fit["free_run_rms_mm"]) f.validation.free_run_rms_mm = fit["free_run_rms_mm"].as<double>();
    if (fit["noise_floor_mm"]) f.validation.noise_floor_mm = fit["noise_floor_mm"].as<double>();
  }
  if (const YAML::Node corr = r["correlations"]) {
    for (const YAML::Node& c : corr) {
      f.correlations.push_back({FindParam(c["a"].as<std::string>()),
                                FindParam(c["b"].as<std::string>()), c["r"].as<double>()});
    }
  }
}

PlantFile PlantFromYaml(const YAML::Node& root, const std::filesystem::path& path) {
  const double version = Number(Require(root, "fhc_plant", path, ""), path, "fhc_plant");
  if (version == 1) {
    Bad(path, "fhc_plant",
        "version 1 was fitted with algebraic motor currents, which biases Coulomb friction; "
        "run fhc-fit again on its session");
  }
  if (version != kVersion) {
    Bad(path, "fhc_plant", "unsupported version (this fhc reads version 2)");
  }
  PlantFile plant;
  plant.source_session = Require(root, "source_session", path, "").as<std::string>();
  plant.validation_session = Require(root, "validation_session", path, "").as<std::string>();
  plant.method = Require(root, "method", path, "").as<std::string>();
  ReadVerdict(root, path, plant);
  const YAML::Node robots = Require(root, "robots", path, "");
  for (int robot = 0; robot < 2; ++robot) {
    const std::string rk = "robot" + std::to_string(robot + 1);
    const YAML::Node r = robots[rk];
    if (!r) continue;
    RobotFit f;
    f.robot = robot;
    f.method = plant.method == "ee" ? Method::kEquationError : Method::kOutputError;
    const std::string where = "robots." + rk + ".";
    ReadParameters(r, path, where, f);
    ReadStructure(r, path, where, f);
    ReadDiagnostics(r, f);
    plant.robots.push_back(f);
  }
  if (plant.robots.empty()) Bad(path, "robots", "has neither robot1 nor robot2");
  return plant;
}

}  // namespace

PlantFile ReadPlantFile(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) {
    throw Error(ExitCode::kNoInput, path.string() + ": no such plant file");
  }
  RequireRegularFile(path, ExitCode::kDataError, "a plant file");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw Error(ExitCode::kIoError, path.string() + ": cannot read");
  // The reader every YAML file goes through: one document, bounded size and aliases,
  // duplicate keys refused (yaml-cpp would answer a lookup with the first of two).
  YAML::Node root;
  try {
    root = config::ParseYamlDocument(text.str(), path.string());
  } catch (const Error& e) {
    throw Error(ExitCode::kDataError, e.what());
  }
  try {
    return PlantFromYaml(root, path);
  } catch (const YAML::Exception& e) {
    // A value of the wrong kind where the reader expects a scalar, list or mapping.
    const std::string line = e.mark.is_null() ? "" : ":" + std::to_string(e.mark.line + 1);
    throw Error(ExitCode::kDataError, path.string() + line + ": malformed plant file: " + e.msg);
  }
}

model::RobotModel LoadPlantModel(const std::filesystem::path& path, const model::RigParams& rig,
                                 int robot) {
  const PlantFile plant = ReadPlantFile(path);
  for (const RobotFit& f : plant.robots) {
    if (f.robot != robot) continue;
    const RobotStructure want = StructureOf(rig.robot[robot]);
    const std::pair<const char*, std::pair<std::array<double, 2>, std::array<double, 2>>> checks[] =
        {{"gear_ratio", {f.structure.gear_ratio, want.gear_ratio}},
         {"resistance", {f.structure.resistance, want.resistance}},
         {"inductance", {f.structure.inductance, want.inductance}},
         {"voltage_limit", {f.structure.voltage_limit, want.voltage_limit}}};
    for (const auto& [name, pair] : checks) {
      for (int j = 0; j < 2; ++j) {
        if (std::abs(pair.first[j] - pair.second[j]) > 1e-9 * std::abs(pair.second[j]) ||
            (pair.second[j] == 0.0 && pair.first[j] != 0.0)) {
          std::ostringstream msg;
          msg << path.string() << ": robot" << robot + 1 << " joint" << j + 1 << " " << name
              << " is " << pair.first[j] << " in the plant file but " << pair.second[j]
              << " in the rig config: the plant was fitted on a different robot or config";
          throw Error(ExitCode::kDataError, msg.str());
        }
      }
    }
    return ToRobotModel(f.estimate, f.structure);
  }
  throw Error(ExitCode::kDataError, path.string() + ": has no fit for robot" +
                                        std::to_string(robot + 1) +
                                        " (run fhc-fit with --robot both)");
}

std::array<model::RobotModel, 2> LoadPlantModels(const std::filesystem::path& path,
                                                 const model::RigParams& rig) {
  return {LoadPlantModel(path, rig, 0), LoadPlantModel(path, rig, 1)};
}

}  // namespace fhc::ident
