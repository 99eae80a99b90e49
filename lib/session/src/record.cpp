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

std::vector<Column> BuildColumns() {
  std::vector<Column> c;
  auto real = [&c](std::string name, std::string unit, std::string meaning, std::size_t offset,
                   bool truth = false) {
    c.push_back(
        {std::move(name), std::move(unit), std::move(meaning), ColumnType::kReal, offset, truth});
  };
  auto integer = [&c](std::string name, std::string unit, std::string meaning, std::size_t offset) {
    c.push_back({std::move(name), std::move(unit), std::move(meaning), ColumnType::kInteger, offset,
                 false});
  };
  const char* axis[2] = {"x", "y"};

  real("t", "s", "time since the start of the exercise", offsetof(TickRecord, t));
  integer("tick", "1", "control tick index (0, 1, 2, ...)", offsetof(TickRecord, tick));
  for (std::size_t r = 0; r < 2; ++r) {
    const std::string p = "r" + std::to_string(r + 1) + "_";
    const std::string who = "robot " + std::to_string(r + 1);
    const std::size_t base = offsetof(TickRecord, robot) + r * sizeof(RobotRecord);
    for (std::size_t j = 0; j < 2; ++j) {
      const std::string jn = std::to_string(j + 1);
      real(p + "q" + jn, "rad", who + " joint " + jn + " angle, measured (calibrated pot)",
           base + offsetof(RobotRecord, q) + j * kD);
    }
    for (std::size_t j = 0; j < 2; ++j) {
      const std::string jn = std::to_string(j + 1);
      integer(p + "counts" + jn, "count", who + " joint " + jn + " raw potentiometer ADC counts",
              base + offsetof(RobotRecord, counts) + j * kI);
    }
    for (std::size_t j = 0; j < 2; ++j) {
      const std::string jn = std::to_string(j + 1);
      real(p + "qref" + jn, "rad", who + " joint " + jn + " reference (inverse kinematics)",
           base + offsetof(RobotRecord, qref) + j * kD);
    }
    for (std::size_t j = 0; j < 2; ++j) {
      const std::string jn = std::to_string(j + 1);
      real(p + "u" + jn, "V", who + " joint " + jn + " drive voltage command",
           base + offsetof(RobotRecord, u) + j * kD);
    }
    for (std::size_t a = 0; a < 2; ++a) {
      real(p + axis[a], "m",
           who + " cuff position x_" + std::to_string(r + 1) + " (" + axis[a] +
               ", forward kinematics of the measured angles)",
           base + offsetof(RobotRecord, x) + a * kD);
    }
    for (std::size_t a = 0; a < 2; ++a) {
      real(p + axis[a] + "d", "m",
           who + " taught trajectory x_" + std::to_string(r + 1) + "^d (" + axis[a] + ", eq. 1)",
           base + offsetof(RobotRecord, xd) + a * kD);
    }
    for (std::size_t a = 0; a < 2; ++a) {
      real(p + axis[a] + "ref", "m",
           who + " Cartesian reference x^d + R_" + std::to_string(r + 1) + " (" + axis[a] + ")",
           base + offsetof(RobotRecord, xref) + a * kD);
    }
  }
  const std::size_t coord = offsetof(TickRecord, coord);
  for (std::size_t a = 0; a < 2; ++a) {
    real(std::string("eA_") + axis[a], "m",
         std::string("connection-vector error e_A = A - A_o (eq. 5-6), ") + axis[a],
         coord + offsetof(CoordinatorRecord, e_a) + a * kD);
  }
  for (std::size_t a = 0; a < 2; ++a) {
    real(std::string("R1_") + axis[a], "m",
         std::string("coordinator compensation R1 for robot 1 (Tables 1-2), ") + axis[a],
         coord + offsetof(CoordinatorRecord, r1) + a * kD);
  }
  for (std::size_t a = 0; a < 2; ++a) {
    real(std::string("R2_") + axis[a], "m",
         std::string("coordinator compensation R2 for robot 2 (Tables 1-2), ") + axis[a],
         coord + offsetof(CoordinatorRecord, r2) + a * kD);
  }
  for (std::size_t a = 0; a < 2; ++a) {
    integer(std::string("engaged_") + axis[a], "1",
            std::string("hysteresis switch engaged (1) or not (0), ") + axis[a],
            coord + offsetof(CoordinatorRecord, engaged) + a * kI);
  }
  const std::size_t loop = offsetof(TickRecord, loop);
  real("latency_us", "us", "wake-up latency after the tick's absolute deadline",
       loop + offsetof(LoopRecord, latency_us));
  real("busy_us", "us", "time from wake-up to the end of the tick's work",
       loop + offsetof(LoopRecord, busy_us));
  integer("overruns", "1", "deadlines missed since the start (cumulative)",
          loop + offsetof(LoopRecord, overruns));
  integer("fault", "1", "safety supervisor fault code (0 = none; see session.yaml events)",
          loop + offsetof(LoopRecord, fault));

  const std::size_t truth = offsetof(TickRecord, truth);
  for (std::size_t r = 0; r < 2; ++r) {
    for (std::size_t j = 0; j < 2; ++j) {
      const std::string rj = std::to_string(r + 1) + "_q" + std::to_string(j + 1);
      real("true_r" + rj, "rad",
           "sim truth: robot " + std::to_string(r + 1) + " joint " + std::to_string(j + 1) +
               " angle",
           truth + offsetof(TruthRecord, q) + (2 * r + j) * kD, true);
    }
  }
  for (std::size_t r = 0; r < 2; ++r) {
    for (std::size_t j = 0; j < 2; ++j) {
      const std::string rj = std::to_string(r + 1) + "_tau" + std::to_string(j + 1);
      real("true_r" + rj, "N·m",
           "sim truth: robot " + std::to_string(r + 1) + " joint " + std::to_string(j + 1) +
               " torque due to the arm load",
           truth + offsetof(TruthRecord, tau) + (2 * r + j) * kD, true);
    }
  }
  real("true_arm_q1", "rad", "sim truth: arm shoulder angle", truth + offsetof(TruthRecord, arm_q),
       true);
  real("true_arm_q2", "rad", "sim truth: arm elbow angle",
       truth + offsetof(TruthRecord, arm_q) + kD, true);
  return c;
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
