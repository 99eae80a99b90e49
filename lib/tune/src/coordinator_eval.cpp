// fhc-tune eval: the coordinator's two engines on CSV points, as the exported files
// evaluate them (exact centre of area, in the chosen unit).
#include <array>
#include <charconv>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/coord/fuzzy_coordinator.h"
#include "fhc/core/number_format.h"
#include "fhc/core/text.h"
#include "fhc/tune/coordinator_files.h"

namespace fhc::tune {
namespace {

constexpr std::array<const char*, 4> kColumns = {"e_A", "e_1", "e_2", "engaged"};

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.emplace_back(TrimSpace(line.substr(start, comma - start)));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

double ParseField(const std::string& text, const std::string& where) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    throw Error(ExitCode::kDataError, where + ": '" + text + "' is not a finite number");
  }
  return v;
}

bool ParseEngaged(const std::string& text, const std::string& where) {
  if (text == "1" || text == "true") return true;
  if (text == "0" || text == "false") return false;
  throw Error(ExitCode::kDataError, where + ": engaged must be 0 or 1, got '" + text + "'");
}

// The column index of each of kColumns in the header.
std::array<std::size_t, 4> FindColumns(const std::vector<std::string>& header,
                                       const std::string& source) {
  std::array<std::size_t, 4> at{};
  for (std::size_t c = 0; c < kColumns.size(); ++c) {
    std::size_t k = 0;
    while (k < header.size() && header[k] != kColumns[c]) ++k;
    if (k == header.size()) {
      throw Error(ExitCode::kDataError,
                  source + ":1: no column '" + kColumns[c] + "' (needs e_A, e_1, e_2, engaged)");
    }
    at[c] = k;
  }
  return at;
}

bool InRange(const fuzzy::EngineSpec<double>& spec, const std::array<double, 3>& x) {
  for (std::size_t i = 0; i < 3; ++i) {
    if (x[i] < spec.inputs[i].minimum || x[i] > spec.inputs[i].maximum) return false;
  }
  return true;
}

}  // namespace

CoordinatorEvaluation EvaluateCoordinatorCsv(const coord::CoordinatorParams<double>& params,
                                             const LengthUnit& unit, std::istream& in,
                                             const std::string& source) {
  const coord::FuzzyCoordinator<double> coordinator(params);
  const std::array<fuzzy::EngineSpec<double>, 2> specs = {
      coord::FuzzyCoordinatorSpec(params, false), coord::FuzzyCoordinatorSpec(params, true)};
  CoordinatorEvaluation result;
  std::string line;
  if (!std::getline(in, line)) throw Error(ExitCode::kDataError, source + ": empty file");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = SplitCsv(line);
  const std::array<std::size_t, 4> at = FindColumns(header, source);
  result.csv = line + ",R1,R2,in_range\n";
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (TrimSpace(line).empty()) continue;
    const std::string where = source + ":" + std::to_string(line_no);
    const std::vector<std::string> f = SplitCsv(line);
    if (f.size() != header.size()) {
      throw Error(ExitCode::kDataError, where + ": " + std::to_string(f.size()) +
                                            " fields, the header has " +
                                            std::to_string(header.size()));
    }
    std::array<double, 3> x{};
    for (std::size_t i = 0; i < 3; ++i) x[i] = ParseField(f[at[i]], where) / unit.scale;
    const bool engaged = ParseEngaged(f[at[3]], where);
    const auto y = coordinator.engine(engaged).Evaluate({x[0], x[1], x[2]});
    const bool in_range = InRange(specs[engaged], x);
    result.out_of_range += !in_range;
    ++result.rows;
    result.csv += line + "," + FormatShortest(y[0] * unit.scale) + "," +
                  FormatShortest(y[1] * unit.scale) + "," + (in_range ? "1" : "0") + "\n";
  }
  return result;
}

}  // namespace fhc::tune
