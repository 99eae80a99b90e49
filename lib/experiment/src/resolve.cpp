#include "fhc/experiment/resolve.h"

#include <algorithm>
#include <string_view>

#include "fhc/core/paths.h"
#include "fhc/core/status.h"

namespace fhc::experiment {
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
void AddExercise(config::ConfigDocument& doc, const std::string& reference) {
  if (EndsWith(reference, ".csv")) {
    const fs::path csv = ResolveDataFile(reference);
    YAML::Node node(YAML::NodeType::Map);
    node["name"] = csv.stem().string();
    node["description"] = "taught trajectory " + csv.string();
    node["csv"] = csv.string();
    // The CSV says how it is meant to run ("# arm_attached: false" from fhc-fit excitation);
    // without it a taught trajectory runs with the arm attached, as it was taught.
    for (const auto& [key, value] : control::ReadCuffCsvAttributes(csv)) {
      if (key == "arm_attached") node["arm_attached"] = value == "true";
    }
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
    doc.AddNode(config::WriteConfig(BuiltinExercise(reference)), "built-in exercise " + reference,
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

Exercise LoadExercise(const std::string& reference) {
  config::ConfigDocument doc;
  AddExercise(doc, reference);
  Exercise exercise = config::ReadConfig<Exercise>(doc, "exercise");
  ResolveExerciseCsv(exercise);
  return exercise;
}

ResolvedConfig ResolveConfig(const ConfigSources& sources) {
  ResolvedConfig out;
  config::ConfigDocument& doc = out.document;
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
  for (const char* key : {"daq", "loop", "safety", "calibration", "sim", "control", "subject"}) {
    if (!HasKey(doc.root(), key)) missing[key] = YAML::Node(YAML::NodeType::Map);
  }
  if (!HasKey(doc.root(), "backend")) missing["backend"] = "sim";
  if (missing.size() > 0) doc.AddNode(missing, "(defaults)");
  doc.ApplyOverrides(sources.overrides);

  // The defaults of the channel map and the controllers derive from the simulated rig and
  // the loop rate, so those two are read first; the full read below sees them again.
  SimSection sim;
  LoopSettings loop;
  if (HasKey(doc.root(), "sim")) config::ReadConfig(doc, sim, "sim");
  if (HasKey(doc.root(), "loop")) config::ReadConfig(doc, loop, "loop");
  CaptureConfig config = DefaultCaptureConfig(sim.rig, loop.rate_hz);
  config::ReadConfig(doc, config);
  config.sim.rig.control_period = 1.0 / config.loop.rate_hz;
  config.control.rate_hz = config.loop.rate_hz;
  for (int r = 0; r < 2; ++r) {
    config.control.geometry[static_cast<std::size_t>(r)] =
        config.sim.rig.robot[static_cast<std::size_t>(r)].geometry;
  }
  ResolveExerciseCsv(config.exercise);
  ValidateCaptureConfig(config);
  out.config = std::move(config);
  out.resolved = config::WriteConfig(out.config);
  return out;
}

}  // namespace fhc::experiment
