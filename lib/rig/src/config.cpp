#include "fhc/rig/config.h"

#include <algorithm>
#include <string_view>

#include "fhc/core/paths.h"
#include "fhc/core/status.h"
#include "fhc/daq/factory.h"
#include "fhc/rig/sim_daq.h"
#include "fhc/rig/sim_run.h"

namespace fhc::rig {
namespace fs = std::filesystem;

namespace {

// A data file as given (absolute or relative to the working directory), else relative to the
// shipped data directory (DataRoot()/data, e.g. "trajectories/reach.csv").
fs::path ResolveDataFile(const std::string& reference) {
  std::error_code ec;
  if (fs::exists(reference, ec)) return fs::path(reference);
  const fs::path shipped = DataRoot() / "data" / reference;
  if (fs::path(reference).is_relative() && fs::exists(shipped, ec)) return shipped;
  throw Error(ExitCode::kNoInput, "'" + reference + "': no such file (looked also in " +
                                      (DataRoot() / "data").string() + ")");
}

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

// Puts the exercise a reference names under the document's "exercise" key: a shipped or
// given YAML file, a taught CSV run as it is, or a built-in exercise (C++ description).
void AddExercise(session::ConfigDocument& doc, const std::string& reference) {
  if (EndsWith(reference, ".csv")) {
    const fs::path csv = ResolveDataFile(reference);
    YAML::Node node(YAML::NodeType::Map);
    node["name"] = csv.stem().string();
    node["description"] = "taught trajectory " + csv.string();
    node["csv"] = csv.string();
    doc.AddNode(node, "--exercise " + reference, "exercise");
    return;
  }
  const std::vector<std::string> builtin = BuiltinExerciseNames();
  const bool is_builtin = std::find(builtin.begin(), builtin.end(), reference) != builtin.end();
  fs::path file;
  try {
    file = ResolveShipped(reference, "configs/exercises", ".yaml");
  } catch (const Error& e) {
    if (e.code() != ExitCode::kNoInput) throw;
    if (!is_builtin) {
      std::string known;
      for (const std::string& n : builtin) known += (known.empty() ? "" : ", ") + n;
      std::vector<std::string> shipped;
      std::error_code ec;
      for (const auto& entry : fs::directory_iterator(DataRoot() / "configs/exercises", ec)) {
        if (entry.path().extension() == ".yaml") shipped.push_back(entry.path().stem().string());
      }
      std::sort(shipped.begin(), shipped.end());
      std::string files;
      for (const std::string& n : shipped) files += (files.empty() ? "" : ", ") + n;
      throw Error(ExitCode::kNoInput,
                  "exercise '" + reference +
                      "': no such file or shipped exercise (built-in: " + known +
                      (files.empty() ? "" : "; shipped in configs/exercises: " + files) + ")");
    }
    doc.AddNode(session::WriteConfig(BuiltinExercise(reference)), "built-in exercise " + reference,
                "exercise");
    return;
  }
  doc.AddFile(file, "exercise");
}

void ResolveExerciseCsv(Exercise& exercise) {
  if (!exercise.csv.empty()) exercise.csv = ResolveDataFile(exercise.csv.string());
}

bool HasKey(const YAML::Node& root, const char* key) {
  return root.IsMap() && root[key].IsDefined() && !root[key].IsNull();
}

}  // namespace

CaptureConfig DefaultCaptureConfig(const model::RigParams& rig, double rate_hz) {
  CaptureConfig c;
  c.loop.rate_hz = rate_hz;
  c.sim.rig = rig;
  c.sim.rig.control_period = 1.0 / rate_hz;
  c.daq.channels = SimDaq::MatchingChannelMap(c.sim.rig);
  c.control = DefaultControlSetup(c.sim.rig);
  return c;
}

Exercise LoadExercise(const std::string& reference) {
  session::ConfigDocument doc;
  AddExercise(doc, reference);
  Exercise exercise = session::ReadConfig<Exercise>(doc, "exercise");
  ResolveExerciseCsv(exercise);
  return exercise;
}

ResolvedConfig ResolveConfig(const ConfigSources& sources) {
  ResolvedConfig out;
  session::ConfigDocument& doc = out.document;
  const fs::path rig_file = sources.rig_file.empty()
                                ? DataRoot() / "configs/rig/sim.yaml"
                                : ResolveShipped(sources.rig_file.string(), "configs/rig", ".yaml");
  doc.AddFile(rig_file);
  const fs::path control_file =
      sources.control_file.empty()
          ? DataRoot() / "configs/control.yaml"
          : ResolveShipped(sources.control_file.string(), "configs", ".yaml");
  doc.AddFile(control_file, "control");
  if (!sources.exercise.empty()) AddExercise(doc, sources.exercise);
  // Every key is optional, so a file may leave out whole sections; --set must still reach
  // them (the document refuses overrides under top-level keys it does not have).
  YAML::Node missing(YAML::NodeType::Map);
  for (const char* key : {"daq", "loop", "safety", "calibration", "sim", "control"}) {
    if (!HasKey(doc.root(), key)) missing[key] = YAML::Node(YAML::NodeType::Map);
  }
  if (!HasKey(doc.root(), "backend")) missing["backend"] = "sim";
  if (missing.size() > 0) doc.AddNode(missing, "(defaults)");
  doc.ApplyOverrides(sources.overrides);

  // The defaults of the channel map and the controllers derive from the simulated rig and
  // the loop rate, so those two are read first; the full read below sees them again.
  SimSection sim;
  LoopSettings loop;
  if (HasKey(doc.root(), "sim")) session::ReadConfig(doc, sim, "sim");
  if (HasKey(doc.root(), "loop")) session::ReadConfig(doc, loop, "loop");
  CaptureConfig config = DefaultCaptureConfig(sim.rig, loop.rate_hz);
  session::ReadConfig(doc, config);
  config.sim.rig.control_period = 1.0 / config.loop.rate_hz;
  config.control.rate_hz = config.loop.rate_hz;
  for (int r = 0; r < 2; ++r) {
    config.control.geometry[static_cast<std::size_t>(r)] =
        config.sim.rig.robot[static_cast<std::size_t>(r)].geometry;
  }
  ResolveExerciseCsv(config.exercise);
  ValidateCaptureConfig(config);
  out.config = std::move(config);
  out.resolved = session::WriteConfig(out.config);
  return out;
}

model::RigParams SimRigFor(const CaptureConfig& config) {
  model::RigParams rig = config.sim.rig;
  rig.control_period = 1.0 / config.loop.rate_hz;
  rig.load_events.insert(rig.load_events.end(), config.exercise.load_events.begin(),
                         config.exercise.load_events.end());
  std::stable_sort(
      rig.load_events.begin(), rig.load_events.end(),
      [](const model::LoadEvent& a, const model::LoadEvent& b) { return a.time < b.time; });
  rig.arm_attached = rig.arm_attached && config.exercise.arm_attached;
  return rig;
}

void ValidateCaptureConfig(const CaptureConfig& config) {
  const bool sim = config.backend == "sim";
  if (!sim) {
    const std::vector<std::string> known = daq::KnownDaqBackends();
    if (std::find(known.begin(), known.end(), config.backend) == known.end()) {
      std::vector<std::string_view> names = {"sim"};
      for (const std::string& n : known) names.push_back(n);
      throw Error(ExitCode::kConfig, "backend: unknown DAQ backend '" + config.backend + "'" +
                                         session::SuggestNearest(config.backend, names));
    }
    if (config.loop.pace == Pace::kFree) {
      throw Error(ExitCode::kConfig, "loop.pace: 'free' runs only on the sim backend; the " +
                                         config.backend + " backend drives real motors and " +
                                         "runs realtime");
    }
    const SimFaults& f = config.sim.faults;
    if (f.sensor_stuck || f.sensor_rail || f.sensor_jump || f.joint_push || f.twist ||
        f.overrun_burst) {
      throw Error(ExitCode::kConfig,
                  "sim.faults: faults can be injected only on the sim "
                  "backend (backend is " +
                      config.backend + ")");
    }
  }
  daq::ValidateChannelMap(config.daq.channels);
  model::ValidateRig(SimRigFor(config));
  if (sim) {
    for (int r = 0; r < 2; ++r) {
      for (int j = 0; j < 2; ++j) {
        const int k = daq::JointIndex(r + 1, j + 1);
        const int bits =
            config.sim.rig.sensor[static_cast<std::size_t>(r)][static_cast<std::size_t>(j)].bits;
        const int map_bits = config.daq.channels.joints[static_cast<std::size_t>(k)].adc_bits;
        if (bits != map_bits) {
          throw Error(ExitCode::kConfig,
                      "daq.channels." + std::string(k < 2 ? "robot1" : "robot2") + "_joint" +
                          std::to_string(j + 1) + ".adc_bits: " + std::to_string(map_bits) +
                          " does not match the simulated sensor's " + std::to_string(bits) +
                          " bits");
        }
      }
    }
  }
  if (config.loop.pace == Pace::kFree && config.sim.faults.overrun_burst) {
    throw Error(ExitCode::kConfig,
                "sim.faults.overrun_burst: needs loop.pace realtime (a "
                "free-running loop has no deadlines to miss)");
  }
}

}  // namespace fhc::rig
