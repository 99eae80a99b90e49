#include "fhc/session/record.h"

#include <charconv>
#include <cstddef>
#include <cstring>

#include "fhc/core/number_format.h"

namespace fhc::session {
namespace {

constexpr std::size_t kD = sizeof(double);
constexpr std::size_t kI = sizeof(std::int64_t);
static_assert(kD == kI, "offset arithmetic below assumes 8-byte cells");

constexpr ColumnType kReal = ColumnType::kReal;
constexpr ColumnType kInteger = ColumnType::kInteger;

// One row of the column table: `cells` (1 or 2) consecutive 8-byte cells from `offset`
// inside its group's record. In name and meaning, {r} is the robot number, {j} the cell's
// number (joint 1, 2) and {a} its axis letter (x, y).
struct ColumnRow {
  const char* name;
  const char* unit;
  ColumnType type;
  std::size_t offset;
  int cells;
  const char* meaning;
  bool may_be_nan = false;  // NaN: "not applicable" (see Column::may_be_nan)
};

// Rows whose record sits at `base` in TickRecord, repeated for `robots` robots
// `robot_stride` bytes apart (robot outermost, then row, then cell).
struct ColumnGroup {
  std::span<const ColumnRow> rows;
  std::size_t base;
  int robots;
  std::size_t robot_stride;
  bool sim_truth;
};

constexpr ColumnRow kClockColumns[] = {
    {"t", "s", kReal, offsetof(TickRecord, t), 1, "time since the start of the exercise"},
    {"tick", "1", kInteger, offsetof(TickRecord, tick), 1, "control tick index (0, 1, 2, ...)"},
};

constexpr ColumnRow kRobotColumns[] = {
    {"r{r}_q{j}", "rad", kReal, offsetof(RobotRecord, q), 2,
     "robot {r} joint {j} angle, measured (calibrated pot)"},
    {"r{r}_counts{j}", "count", kInteger, offsetof(RobotRecord, counts), 2,
     "robot {r} joint {j} raw potentiometer ADC counts"},
    {"r{r}_qref{j}", "rad", kReal, offsetof(RobotRecord, qref), 2,
     "robot {r} joint {j} reference (inverse kinematics)"},
    {"r{r}_u{j}", "V", kReal, offsetof(RobotRecord, u), 2,
     "robot {r} joint {j} drive voltage command"},
    {"r{r}_{a}", "m", kReal, offsetof(RobotRecord, x), 2,
     "robot {r} cuff position x_{r} ({a}, forward kinematics of the measured angles)"},
    {"r{r}_{a}d", "m", kReal, offsetof(RobotRecord, xd), 2,
     "robot {r} taught trajectory x_{r}^d ({a}, eq. 1); NaN in a joint-space exercise", true},
    {"r{r}_{a}ref", "m", kReal, offsetof(RobotRecord, xref), 2,
     "robot {r} Cartesian reference x^d + R_{r} ({a}); NaN in a joint-space exercise", true},
};

constexpr ColumnRow kCoordinatorColumns[] = {
    {"eA_{a}", "m", kReal, offsetof(CoordinatorRecord, e_a), 2,
     "connection-vector error e_A = A - A_o (eq. 5-6), {a}"},
    {"R1_{a}", "m", kReal, offsetof(CoordinatorRecord, r1), 2,
     "coordinator compensation R1 for robot 1 (Tables 1-2), {a}"},
    {"R2_{a}", "m", kReal, offsetof(CoordinatorRecord, r2), 2,
     "coordinator compensation R2 for robot 2 (Tables 1-2), {a}"},
    {"engaged_{a}", "1", kInteger, offsetof(CoordinatorRecord, engaged), 2,
     "hysteresis switch engaged (1) or not (0), {a}"},
};

constexpr ColumnRow kLoopColumns[] = {
    {"latency_us", "us", kReal, offsetof(LoopRecord, latency_us), 1,
     "wake-up latency after the tick's absolute deadline"},
    {"busy_us", "us", kReal, offsetof(LoopRecord, busy_us), 1,
     "time from wake-up to the end of the tick's work"},
    {"overruns", "1", kInteger, offsetof(LoopRecord, overruns), 1,
     "deadlines missed since the start (cumulative)"},
    {"fault", "1", kInteger, offsetof(LoopRecord, fault), 1,
     "safety supervisor fault code (0 = none; see session.yaml events)"},
};

// TruthRecord's q and tau are [robot][joint]: one group each, so that all angles come
// before all torques.
constexpr ColumnRow kTruthAngleColumns[] = {
    {"true_r{r}_q{j}", "rad", kReal, offsetof(TruthRecord, q), 2,
     "sim truth: robot {r} joint {j} angle"},
};
constexpr ColumnRow kTruthTorqueColumns[] = {
    {"true_r{r}_tau{j}", "N·m", kReal, offsetof(TruthRecord, tau), 2,
     "sim truth: robot {r} joint {j} torque due to the arm load"},
};
constexpr ColumnRow kTruthArmColumns[] = {
    {"true_arm_q1", "rad", kReal, offsetof(TruthRecord, arm_q), 1,
     "sim truth: arm shoulder angle (NaN: the arm is detached)", true},
    {"true_arm_q2", "rad", kReal, offsetof(TruthRecord, arm_q) + kD, 1,
     "sim truth: arm elbow angle (NaN: the arm is detached)", true},
};

// File order; the sim-truth groups come last (Columns(false) is a prefix).
constexpr ColumnGroup kColumnGroups[] = {
    {kClockColumns, 0, 1, 0, false},
    {kRobotColumns, offsetof(TickRecord, robot), 2, sizeof(RobotRecord), false},
    {kCoordinatorColumns, offsetof(TickRecord, coord), 1, 0, false},
    {kLoopColumns, offsetof(TickRecord, loop), 1, 0, false},
    {kTruthAngleColumns, offsetof(TickRecord, truth), 2, 2 * kD, true},
    {kTruthTorqueColumns, offsetof(TickRecord, truth), 2, 2 * kD, true},
    {kTruthArmColumns, offsetof(TickRecord, truth), 1, 0, true},
};

// `pattern` with {r}, {j} and {a} filled in for robot r and cell c (both from 0).
std::string FillPattern(std::string_view pattern, std::size_t r, std::size_t c) {
  const char* axis[2] = {"x", "y"};
  std::string out;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    const std::string_view rest = pattern.substr(i);
    if (rest.starts_with("{r}")) {
      out += std::to_string(r + 1);
    } else if (rest.starts_with("{j}")) {
      out += std::to_string(c + 1);
    } else if (rest.starts_with("{a}")) {
      out += axis[c];
    } else {
      out += pattern[i];
      continue;
    }
    i += 2;
  }
  return out;
}

std::vector<Column> BuildColumns() {
  std::vector<Column> columns;
  for (const ColumnGroup& g : kColumnGroups) {
    for (std::size_t r = 0; r < static_cast<std::size_t>(g.robots); ++r) {
      for (const ColumnRow& row : g.rows) {
        const std::size_t cell = row.type == kReal ? kD : kI;
        for (std::size_t c = 0; c < static_cast<std::size_t>(row.cells); ++c) {
          columns.push_back({FillPattern(row.name, r, c), row.unit, FillPattern(row.meaning, r, c),
                             row.type, g.base + r * g.robot_stride + row.offset + c * cell,
                             g.sim_truth, row.may_be_nan});
        }
      }
    }
  }
  return columns;
}

const std::vector<Column>& AllColumns() {
  static const std::vector<Column> columns = BuildColumns();
  return columns;
}

}  // namespace

std::size_t ColumnCount(bool with_sim_truth) {
  const std::vector<Column>& all = AllColumns();
  if (with_sim_truth) return all.size();
  std::size_t n = 0;
  while (n < all.size() && !all[n].sim_truth) ++n;
  return n;
}

std::span<const Column> Columns(bool with_sim_truth) {
  return std::span<const Column>(AllColumns()).first(ColumnCount(with_sim_truth));
}

const Column* FindColumn(std::string_view name) {
  for (const Column& c : AllColumns()) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

double ColumnValue(const TickRecord& record, const Column& column) noexcept {
  const auto* bytes = reinterpret_cast<const unsigned char*>(&record) + column.offset;
  if (column.type == ColumnType::kReal) {
    double v;
    std::memcpy(&v, bytes, sizeof v);
    return v;
  }
  std::int64_t v;
  std::memcpy(&v, bytes, sizeof v);
  return static_cast<double>(v);
}

std::string ColumnsMarkdown() {
  std::string md = "| column | unit | meaning |\n|---|---|---|\n";
  for (const Column& c : AllColumns()) {
    md += "| `" + c.name + "` | " + c.unit + " | " + c.meaning + " |\n";
  }
  return md;
}

std::string CsvHeader(std::span<const Column> columns) {
  std::string header;
  for (const Column& c : columns) header += (header.empty() ? "" : ",") + c.name;
  return header + "\n";
}

char* FormatCsvRow(const TickRecord& record, std::span<const Column> columns, char* out) noexcept {
  const auto* bytes = reinterpret_cast<const unsigned char*>(&record);
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) *out++ = ',';
    const Column& c = columns[i];
    if (c.type == ColumnType::kReal) {
      double v;
      std::memcpy(&v, bytes + c.offset, sizeof v);
      out = AppendShortest(out, out + kMaxNumberChars, v);
    } else {
      std::int64_t v;
      std::memcpy(&v, bytes + c.offset, sizeof v);
      out = AppendInteger(out, out + kMaxNumberChars, v);
    }
  }
  *out++ = '\n';
  return out;
}

std::ptrdiff_t ParseCsvRow(std::string_view line, std::span<const Column* const> columns,
                           TickRecord& record) noexcept {
  auto* bytes = reinterpret_cast<unsigned char*>(&record);
  const char* p = line.data();
  const char* const end = line.data() + line.size();
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) {
      if (p == end || *p != ',') return static_cast<std::ptrdiff_t>(p == end ? columns.size() : i);
      ++p;
    }
    const Column& c = *columns[i];
    const char* field_end =
        static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(end - p)));
    if (field_end == nullptr) field_end = end;
    if (field_end == p) return static_cast<std::ptrdiff_t>(i);
    if (c.type == ColumnType::kReal) {
      double v;
      const auto [ptr, ec] = std::from_chars(p, field_end, v);
      if (ec != std::errc() || ptr != field_end) return static_cast<std::ptrdiff_t>(i);
      std::memcpy(bytes + c.offset, &v, sizeof v);
    } else {
      std::int64_t v;
      const auto [ptr, ec] = std::from_chars(p, field_end, v);
      if (ec != std::errc() || ptr != field_end) return static_cast<std::ptrdiff_t>(i);
      std::memcpy(bytes + c.offset, &v, sizeof v);
    }
    p = field_end;
  }
  if (p != end) return static_cast<std::ptrdiff_t>(columns.size());
  return -1;
}

}  // namespace fhc::session
