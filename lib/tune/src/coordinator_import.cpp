// Reading an exported (and perhaps edited) coordinator back: the engine files named by the
// sidecar, parsed just far enough to recover the parameters, then compared with the files
// those parameters export to, so an edit that leaves the coordinator's structure is refused.
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "fhc/coord/fuzzy_coordinator.h"
#include "fhc/core/number_format.h"
#include "fhc/core/text.h"
#include "fhc/tune/coordinator_files.h"

namespace fhc::tune {
namespace {

namespace fs = std::filesystem;

struct FileTerm {
  std::string name, kind;  // kind: "Trapezoid" | "Triangle" (FLL names; trapmf/trimf map)
  std::vector<double> p;
};
struct FileVariable {
  std::string name;
  double lo = 0, hi = 0;
  std::vector<FileTerm> terms;
};
struct FileEngine {
  std::string name;
  std::vector<FileVariable> inputs, outputs;
  std::vector<std::string> rules;  // FLL text
};

[[noreturn]] void Refuse(const std::string& where, const std::string& what) {
  throw Error(ExitCode::kConfig, where + ": " + what);
}

std::vector<double> Numbers(std::string_view text, const std::string& where) {
  std::vector<double> v;
  std::istringstream in{std::string(text)};
  for (std::string tok; in >> tok;) {
    double x = 0;
    const auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), x);
    if (ec != std::errc() || end != tok.data() + tok.size() || !std::isfinite(x)) {
      Refuse(where, "'" + tok + "' is not a finite number");
    }
    v.push_back(x);
  }
  return v;
}

std::string ReadFile(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(ExitCode::kNoInput, "cannot read " + file.string());
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

FileEngine ParseFll(const std::string& text, const std::string& source) {
  FileEngine e;
  FileVariable* current = nullptr;
  std::istringstream in(text);
  int line_no = 0;
  for (std::string raw; std::getline(in, raw);) {
    ++line_no;
    const std::string where = source + ":" + std::to_string(line_no);
    const std::string line(TrimSpace(raw));
    const std::size_t colon = line.find(':');
    if (line.empty() || line[0] == '#' || colon == std::string::npos) continue;
    const std::string key = line.substr(0, colon);
    const std::string value(TrimSpace(std::string_view(line).substr(colon + 1)));
    if (key == "Engine") e.name = value;
    if (key == "InputVariable" || key == "OutputVariable") {
      auto& side = key == "InputVariable" ? e.inputs : e.outputs;
      side.push_back({value, 0, 0, {}});
      current = &side.back();
    } else if (key == "RuleBlock") {
      current = nullptr;
    } else if (key == "range" && current) {
      const auto r = Numbers(value, where);
      if (r.size() != 2) Refuse(where, "range needs two numbers");
      current->lo = r[0];
      current->hi = r[1];
    } else if (key == "term" && current) {
      std::istringstream t(value);
      FileTerm term;
      t >> term.name >> term.kind;
      std::string rest;
      std::getline(t, rest);
      term.p = Numbers(rest, where);
      current->terms.push_back(term);
    } else if (key == "rule") {
      e.rules.push_back(value);
    }
  }
  return e;
}

// "'N':'trapmf',[a b c d]" -> term.
FileTerm FisTerm(const std::string& value, const std::string& where) {
  const std::size_t q1 = value.find('\''), q2 = value.find('\'', q1 + 1);
  const std::size_t k1 = value.find('\'', q2 + 1), k2 = value.find('\'', k1 + 1);
  const std::size_t b1 = value.find('['), b2 = value.find(']');
  if (q2 == std::string::npos || k2 == std::string::npos || b2 == std::string::npos || b1 > b2) {
    Refuse(where, "cannot read the membership function '" + value + "'");
  }
  FileTerm t;
  t.name = value.substr(q1 + 1, q2 - q1 - 1);
  const std::string kind = value.substr(k1 + 1, k2 - k1 - 1);
  t.kind = kind == "trapmf" ? "Trapezoid" : kind == "trimf" ? "Triangle" : kind;
  t.p = Numbers(value.substr(b1 + 1, b2 - b1 - 1), where);
  return t;
}

// "[Rules]" line "3 3 3, 1 2 (1) : 1" -> FLL text, by the variables' term names.
std::string FisRule(const std::string& line, const FileEngine& e, const std::string& where) {
  const std::size_t comma = line.find(','), paren = line.find('(');
  if (comma == std::string::npos || paren == std::string::npos || paren < comma) {
    Refuse(where, "cannot read the rule '" + line + "'");
  }
  const auto in = Numbers(line.substr(0, comma), where);
  const auto out = Numbers(line.substr(comma + 1, paren - comma - 1), where);
  if (in.size() != e.inputs.size() || out.size() != e.outputs.size()) {
    Refuse(where, "the rule '" + line + "' does not match the variables");
  }
  auto clauses = [&](const std::vector<FileVariable>& side, const std::vector<double>& index) {
    std::string text;
    for (std::size_t v = 0; v < side.size(); ++v) {
      const auto k = static_cast<std::size_t>(index[v]);
      if (k == 0) continue;
      if (k > side[v].terms.size()) Refuse(where, "rule term index out of range: '" + line + "'");
      text += (text.empty() ? "" : " and ") + side[v].name + " is " + side[v].terms[k - 1].name;
    }
    return text;
  };
  return "if " + clauses(e.inputs, in) + " then " + clauses(e.outputs, out);
}

FileEngine ParseFis(const std::string& text, const std::string& source) {
  FileEngine e;
  FileVariable* current = nullptr;
  bool rules = false;
  std::istringstream in(text);
  int line_no = 0;
  for (std::string raw; std::getline(in, raw);) {
    ++line_no;
    const std::string where = source + ":" + std::to_string(line_no);
    const std::string line(TrimSpace(raw));
    if (line.empty() || line[0] == '%' || line[0] == '#') continue;
    if (line[0] == '[') {
      rules = line == "[Rules]";
      current = nullptr;
      if (line.rfind("[Input", 0) == 0) current = &e.inputs.emplace_back();
      if (line.rfind("[Output", 0) == 0) current = &e.outputs.emplace_back();
      continue;
    }
    if (rules) {
      e.rules.push_back(FisRule(line, e, where));
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    auto unquote = [](const std::string& s) {
      return s.size() >= 2 ? s.substr(1, s.size() - 2) : s;
    };
    if (!current && key == "Name") e.name = unquote(value);
    if (!current) continue;
    if (key == "Name") current->name = unquote(value);
    if (key == "Range") {
      const auto r = Numbers(value.substr(1, value.size() - 2), where);
      if (r.size() != 2) Refuse(where, "Range needs two numbers");
      current->lo = r[0];
      current->hi = r[1];
    }
    if (key.rfind("MF", 0) == 0) current->terms.push_back(FisTerm(value, where));
  }
  return e;
}

FileEngine ParseEngine(const fs::path& file, const std::string& format) {
  const std::string text = ReadFile(file);
  return format == "fll" ? ParseFll(text, file.string()) : ParseFis(text, file.string());
}

const FileTerm& Term(const FileEngine& e, bool input, const std::string& var,
                     const std::string& term, std::size_t params, const std::string& source) {
  for (const FileVariable& v : input ? e.inputs : e.outputs) {
    if (v.name != var) continue;
    for (const FileTerm& t : v.terms) {
      if (t.name == term && t.p.size() == params) return t;
    }
  }
  Refuse(source, "no " + std::string(input ? "input" : "output") + " '" + var + "' with a term '" +
                     term + "' of " + std::to_string(params) +
                     " parameters: the file no longer has the coordinator's structure");
}

// The sidecar's exact value when `recovered` is it up to the unit conversion's rounding.
double Snap(double recovered, double original) {
  return std::abs(recovered - original) <= 1e-9 * std::abs(original) ? original : recovered;
}

coord::CoordinatorParams<double> Recover(const FileEngine& engaged, const FileEngine& disengaged,
                                         const CoordinatorSidecar& s,
                                         const std::array<std::string, 2>& sources) {
  const double k = s.unit == "mm" ? 1000.0 : 1.0;
  const FileTerm& band = Term(engaged, true, "eA", "Z", 4, sources[0]);
  const FileTerm& band_off = Term(disengaged, true, "eA", "Z", 4, sources[1]);
  const FileTerm& zero = Term(engaged, true, "e1", "Z", 4, sources[0]);
  const FileTerm& peak = Term(engaged, false, "R1", "P", 3, sources[0]);
  coord::CoordinatorParams<double> p = s.params;
  p.epsilon = Snap(band_off.p[2] / k, s.params.epsilon);
  const double off = Snap(band.p[2] / k, s.params.epsilon * s.params.release_ratio);
  p.release_ratio = Snap(off / p.epsilon, s.params.release_ratio);
  p.band_slope = Snap((band.p[3] - band.p[2]) / k, s.params.band_slope);
  p.zero_band = Snap(zero.p[2] / k, s.params.zero_band);
  p.error_slope = Snap((zero.p[3] - zero.p[2]) / k, s.params.error_slope);
  p.r_max = Snap(peak.p[1] / k, s.params.r_max);
  p.output_width = Snap((peak.p[2] - peak.p[1]) / k, s.params.output_width);
  if (std::abs(s.epsilon - p.epsilon) > 1e-9 * p.epsilon ||
      std::abs(s.release_threshold - off) > 1e-9 * p.epsilon) {
    Refuse(sources[1], "the engines' bands (ε = " + FormatShortest(p.epsilon) +
                           " m, h·ε = " + FormatShortest(off) +
                           " m) differ from the sidecar's switch thresholds (" +
                           FormatShortest(s.epsilon) + " m, " +
                           FormatShortest(s.release_threshold) + " m): edit both or neither");
  }
  coord::Validate(p);
  coord::CheckEpsilon(p.epsilon, sources[1], ExitCode::kConfig);
  return p;
}

// `file` must equal `want` (the export of the recovered parameters) up to number rounding.
void CompareStructure(const FileEngine& file, const FileEngine& want, const std::string& source) {
  const std::string broken = "the file no longer has the coordinator's structure: ";
  if (file.rules != want.rules) Refuse(source, broken + "its rules differ from the coordinator's");
  auto sides = [&](const std::vector<FileVariable>& a, const std::vector<FileVariable>& b) {
    if (a.size() != b.size()) Refuse(source, broken + "the number of variables differs");
    for (std::size_t v = 0; v < a.size(); ++v) {
      const double tol = 1e-9 * (b[v].hi - b[v].lo);
      const std::string where = "variable '" + b[v].name + "'";
      if (a[v].name != b[v].name || a[v].terms.size() != b[v].terms.size()) {
        Refuse(source, broken + where + ": name or terms differ");
      }
      if (std::abs(a[v].lo - b[v].lo) > tol || std::abs(a[v].hi - b[v].hi) > tol) {
        Refuse(source, broken + where + ": the range differs");
      }
      for (std::size_t t = 0; t < b[v].terms.size(); ++t) {
        const FileTerm &x = a[v].terms[t], &y = b[v].terms[t];
        bool same = x.name == y.name && x.kind == y.kind && x.p.size() == y.p.size();
        for (std::size_t i = 0; same && i < y.p.size(); ++i)
          same = std::abs(x.p[i] - y.p[i]) <= tol;
        std::string expected;
        for (double q : y.p) expected += (expected.empty() ? "" : " ") + FormatShortest(q);
        if (!same) {
          Refuse(source, broken + where + " term '" + y.name + "' is not " + y.kind + " [" +
                             expected + "] (the sets stay symmetric, the parameters shared)");
        }
      }
    }
  };
  sides(file.inputs, want.inputs);
  sides(file.outputs, want.outputs);
}

}  // namespace

coord::CoordinatorParams<double> ImportCoordinator(const fs::path& sidecar_file,
                                                   const std::string& format) {
  const CoordinatorSidecar s = ReadCoordinatorSidecar(sidecar_file);
  if (!s.engaged.count(format) || !s.disengaged.count(format)) {
    throw Error(ExitCode::kConfig, sidecar_file.string() + " names no " + format + " files");
  }
  const fs::path dir = sidecar_file.parent_path();
  const std::array<fs::path, 2> paths = {dir / s.engaged.at(format), dir / s.disengaged.at(format)};
  const std::array<FileEngine, 2> files = {ParseEngine(paths[0], format),
                                           ParseEngine(paths[1], format)};
  const coord::CoordinatorParams<double> p =
      Recover(files[0], files[1], s, {paths[0].string(), paths[1].string()});
  CoordinatorExportOptions options;
  options.fll = format == "fll";
  options.fis = format == "fis";
  options.unit = ParseLengthUnit(s.unit, sidecar_file.string() + ": unit");
  options.resolution = s.centroid_resolution;
  const auto want = CoordinatorFiles(p, options, "x");
  CompareStructure(files[0],
                   format == "fll" ? ParseFll(want[0].second, "") : ParseFis(want[0].second, ""),
                   paths[0].string());
  CompareStructure(files[1],
                   format == "fll" ? ParseFll(want[1].second, "") : ParseFis(want[1].second, ""),
                   paths[1].string());
  return p;
}

}  // namespace fhc::tune
