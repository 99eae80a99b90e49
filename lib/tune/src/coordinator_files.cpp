#include "fhc/tune/coordinator_files.h"

#include <charconv>
#include <fstream>
#include <sstream>

#include "fhc/config/binder.h"
#include "fhc/coord/fuzzy_coordinator.h"
#include "fhc/core/number_format.h"
#include "fhc/core/paths.h"
#include "fhc/experiment/control_setup.h"
#include "fhc/fuzzy/export.h"
#include "fhc/model/rig.h"
#include "fhc/tune/run_tune.h"

namespace fhc::tune {
namespace {

namespace fs = std::filesystem;

struct SidecarExport {
  CoordinatorSidecar& s;
};
template <class V>
void Visit(V& v, SidecarExport& e) {
  using config::Range;
  using config::Unit;
  v.Field("unit", e.s.unit, "unit of every value in the engine files: mm or m");
  v.Field("centroid_resolution", e.s.centroid_resolution, Range(1, 1e7),
          "FLL Centroid resolution; evalfis' number of points for the .fis files");
  v.Field("epsilon", e.s.epsilon, Unit("m"), Range(0, 1),
          "switch engages at |e_A| >= ε (engaged engine from then on)");
  v.Field("release_threshold", e.s.release_threshold, Unit("m"), Range(0, 1),
          "switch releases at |e_A| <= h·ε; while disengaged R1 = R2 = 0");
  v.Field("engaged", e.s.engaged, "format -> file of engine fhc_coordinator_engaged (band h·ε)");
  v.Field("disengaged", e.s.disengaged,
          "format -> file of engine fhc_coordinator_disengaged (band ε)");
  v.Check(e.s.unit == "mm" || e.s.unit == "m", "unit must be mm or m");
}
struct SidecarFile {
  CoordinatorSidecar& s;
  coord::CoordinatorType type = coord::CoordinatorType::kFuzzy;
};
template <class V>
void Visit(V& v, SidecarFile& f) {
  SidecarExport e{f.s};
  v.Section("export", e, "the exported engine files (fhc-tune export)");
  experiment::CoordinatorConfigView view{f.type, f.s.params};
  v.Section("coordinator", view, "the coordinator the files were written from (params.h)");
}

std::string Mm(double metres, const LengthUnit& unit) {
  return FormatShortest(metres * unit.scale) + " " + unit.name;
}

std::string Description(const coord::CoordinatorParams<double>& p,
                        const CoordinatorExportOptions& o, bool engaged, const std::string& stem) {
  const double off = p.epsilon * p.release_ratio;
  return std::string("fhc fuzzy hysteresis coordinator, switch state ") +
         (engaged ? "engaged (e_A band h*eps = " + Mm(off, o.unit) + ")"
                  : "disengaged (e_A band eps = " + Mm(p.epsilon, o.unit) +
                        "; fhc gates the output to 0 in this state)") +
         ". Switch: engage at |e_A| >= eps = " + Mm(p.epsilon, o.unit) +
         ", release at |e_A| <= h*eps = " + Mm(off, o.unit) +
         " (h = " + FormatShortest(p.release_ratio) + "). Unit " + o.unit.name +
         ". Centroid resolution " + std::to_string(o.resolution) + " (evalfis(x, fis, " +
         std::to_string(o.resolution) + ")). Inputs outside their ranges: clamp to the range. " +
         "Sidecar: " + stem + ".yaml";
}

std::string SidecarText(const coord::CoordinatorParams<double>& p,
                        const CoordinatorExportOptions& o, const std::string& stem) {
  CoordinatorSidecar s;
  s.unit = o.unit.name;
  s.centroid_resolution = o.resolution;
  s.epsilon = p.epsilon;
  s.release_threshold = p.epsilon * p.release_ratio;
  s.params = p;
  for (const char* ext : {"fll", "fis"}) {
    if (std::string(ext) == "fll" ? !o.fll : !o.fis) continue;
    s.engaged[ext] = stem + "_engaged." + ext;
    s.disengaged[ext] = stem + "_disengaged." + ext;
  }
  SidecarFile file{s};
  return "# Written by fhc-tune export: the switch of the coordinator whose two engines are\n"
         "# the files below (read back by fhc). Lengths in this file are in metres.\n" +
         config::WriteAnnotatedYaml(file);
}

}  // namespace

LengthUnit ParseLengthUnit(const std::string& text, const std::string& option) {
  if (text == "mm") return {"mm", 1000.0};
  if (text == "m") return {"m", 1.0};
  throw Error(ExitCode::kUsage, option + " must be mm or m, got '" + text + "'");
}

void ParseExportFormats(const std::string& text, CoordinatorExportOptions& options) {
  options.fll = text == "fll" || text == "fll,fis" || text == "fis,fll";
  options.fis = text == "fis" || text == "fll,fis" || text == "fis,fll";
  if (!options.fll && !options.fis) {
    throw Error(ExitCode::kUsage, "--format must be fll, fis or fll,fis, got '" + text + "'");
  }
}

std::vector<std::pair<std::string, std::string>> CoordinatorFiles(
    const coord::CoordinatorParams<double>& params, const CoordinatorExportOptions& options,
    const std::string& stem) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const bool engaged : {true, false}) {
    const auto spec = coord::FuzzyCoordinatorSpec(params, engaged);
    fuzzy::ExportOptions e;
    e.unit_scale = options.unit.scale;
    e.centroid_resolution = options.resolution;
    e.closed_shoulders = true;
    e.lock_input_range = true;
    e.description = Description(params, options, engaged, stem);
    const std::string base = stem + (engaged ? "_engaged" : "_disengaged");
    if (options.fll) files.emplace_back(base + ".fll", fuzzy::ExportFll(spec, e));
    if (options.fis) files.emplace_back(base + ".fis", fuzzy::ExportFis(spec, e));
  }
  files.emplace_back(stem + ".yaml", SidecarText(params, options, stem));
  return files;
}

std::vector<fs::path> WriteCoordinatorFiles(const coord::CoordinatorParams<double>& params,
                                            const CoordinatorExportOptions& options,
                                            const fs::path& prefix) {
  const std::string stem = prefix.filename().string();
  if (stem.empty() || stem == "." || stem == "..") {
    throw Error(ExitCode::kUsage, "--out needs a file prefix (e.g. out/fhc_coordinator), got '" +
                                      prefix.string() + "'");
  }
  // The prefix's directory is made as capture makes its --out.
  if (!prefix.parent_path().empty()) {
    std::error_code ec;
    fs::create_directories(prefix.parent_path(), ec);
    if (ec) {
      throw Error(ExitCode::kCantCreate,
                  prefix.parent_path().string() + ": cannot create directory: " + ec.message());
    }
  }
  std::vector<fs::path> written;
  for (const auto& [name, text] : CoordinatorFiles(params, options, stem)) {
    written.push_back(prefix.parent_path() / name);
    WriteText(written.back(), text);
  }
  return written;
}

CoordinatorSidecar ReadCoordinatorSidecar(const fs::path& file) {
  config::ConfigDocument doc;
  doc.AddFile(file);
  CoordinatorSidecar s;
  SidecarFile view{s};
  config::ReadConfig(doc, view);
  return s;
}

coord::CoordinatorParams<double> ReadCoordinatorConfig(const std::string& config,
                                                       const std::vector<std::string>& overrides) {
  config::ConfigDocument doc;
  doc.AddFile(ResolveShipped(config, "configs", ".yaml"), "control");
  doc.ApplyOverrides(overrides);
  experiment::ControlSetup setup = experiment::DefaultControlSetup(model::DefaultRigParams());
  config::ReadConfig(doc, setup, "control");
  if (setup.coordinator == coord::CoordinatorType::kPredictive) {
    throw Error(ExitCode::kConfig,
                config +
                    ": the coordinator type is 'predictive', which is not a fuzzy engine: "
                    "its rate filter, dwell timer and shift filters are state no FLL/.fis "
                    "file can hold, so it is not exported (--set "
                    "control.coordinator.type=fuzzy exports the fuzzy coordinator)");
  }
  if (setup.coordinator != coord::CoordinatorType::kFuzzy) {
    throw Error(ExitCode::kConfig,
                config + ": the coordinator type is '" +
                    std::string(coord::CoordinatorTypeName(setup.coordinator)) +
                    "', which has no fuzzy engine (--set control.coordinator.type=fuzzy "
                    "exports its fuzzy parameters)");
  }
  return setup.coordinator_params;
}

}  // namespace fhc::tune
