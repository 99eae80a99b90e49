// One control tick as it is logged to samples.csv (DESIGN §8), and the one column table that
// names, documents and locates every field. The writer, the reader, the header check and
// the README's column table are all generated from Columns(); nothing else lists columns.
//
// Units are SI (DESIGN §3) except the loop timings, which are microseconds as their names
// say. Integer-valued columns (tick, ADC counts, engagement flags, overruns, fault code) are
// std::int64_t so they survive a round trip exactly.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace fhc::session {

/// What one robot did in one tick. Index 0/1 = joint 1/2 or axis x/y.
struct RobotRecord {
  std::array<double, 2> q{};             ///< measured joint angles q1, q2 [rad]
  std::array<std::int64_t, 2> counts{};  ///< raw potentiometer ADC counts
  std::array<double, 2> qref{};          ///< joint references from inverse kinematics [rad]
  std::array<double, 2> u{};             ///< drive voltage commands [V]
  std::array<double, 2> x{};             ///< cuff position x, y (FK of q) [m]
  std::array<double, 2> xd{};            ///< taught trajectory x_d (eq. 1) [m]
  std::array<double, 2> xref{};          ///< reference x_d + R_i into the IMC [m]
};

/// The coordinator's view per Cartesian axis (paper §3–4). Index 0/1 = axis x/y.
struct CoordinatorRecord {
  std::array<double, 2> e_a{};            ///< e_A = A − A_o (eq. 5–6) [m]
  std::array<double, 2> r1{};             ///< compensation R1 for robot 1 [m]
  std::array<double, 2> r2{};             ///< compensation R2 for robot 2 [m]
  std::array<std::int64_t, 2> engaged{};  ///< hysteresis switch state, 0 or 1
};

/// Real-time loop health for this tick.
struct LoopRecord {
  double latency_us = 0;      ///< wake-up latency after the absolute deadline [µs]
  double busy_us = 0;         ///< time from wake-up to the end of the tick's work [µs]
  std::int64_t overruns = 0;  ///< deadlines missed since the start (cumulative)
  std::int64_t fault = 0;     ///< safety supervisor fault code, 0 = none
};

/// Simulated truth, logged only by the sim backend.
struct TruthRecord {
  std::array<std::array<double, 2>, 2> q{};    ///< [robot][joint] true joint angles [rad]
  std::array<std::array<double, 2>, 2> tau{};  ///< [robot][joint] joint torque due to the arm [N·m]
  std::array<double, 2> arm_q{};               ///< arm shoulder and elbow angles [rad]
};

/// Everything logged per tick. Trivially copyable so it crosses the SPSC ring by memcpy.
struct TickRecord {
  double t = 0;           ///< time since the start of the exercise [s]
  std::int64_t tick = 0;  ///< control tick index
  std::array<RobotRecord, 2> robot{};
  CoordinatorRecord coord;
  LoopRecord loop;
  TruthRecord truth;
};
static_assert(std::is_trivially_copyable_v<TickRecord>);
static_assert(std::is_standard_layout_v<TickRecord>);

enum class ColumnType : std::uint8_t { kReal, kInteger };

/// One samples.csv column: its name, unit, meaning and where it lives in a TickRecord.
struct Column {
  std::string name;
  std::string unit;
  std::string meaning;
  ColumnType type = ColumnType::kReal;
  std::size_t offset = 0;  ///< byte offset of the double / int64 inside TickRecord
  bool sim_truth = false;  ///< present only in sessions with simulated truth
  /// NaN is a value of this column meaning "not applicable" (a joint-space exercise has no
  /// Cartesian target; a detached arm has no angles). Every other real column is finite
  /// in a readable session (ReadSession refuses NaN and ±Inf there).
  bool may_be_nan = false;
};

/// Every column in file order; the sim-truth columns come last, so a session without truth
/// has exactly the first ColumnCount(false) of them.
std::span<const Column> Columns(bool with_sim_truth = true);
std::size_t ColumnCount(bool with_sim_truth);
/// The column of that name, or nullptr.
const Column* FindColumn(std::string_view name);

/// Value of a column in a record, as a double (integers converted exactly up to 2^53).
double ColumnValue(const TickRecord& record, const Column& column) noexcept;

/// The README's column table: | column | unit | meaning |, one row per column.
std::string ColumnsMarkdown();

// ---- CSV rows. One row = the record's columns in the given order, comma separated, '\n'.

/// Upper bound on the length of one formatted row of n columns (including the newline).
constexpr std::size_t MaxRowChars(std::size_t n) { return n * 33 + 1; }

/// Header row "t,tick,...\n" for these columns.
std::string CsvHeader(std::span<const Column> columns);

/// Format `record` at `out` (at least MaxRowChars(columns.size()) bytes); returns one past
/// the newline. Doubles in shortest round-trip form. Real-time safe: no allocation.
char* FormatCsvRow(const TickRecord& record, std::span<const Column> columns, char* out) noexcept;

/// Parse one row (without its newline) whose fields are `columns` in order into `record`.
/// Returns the index of the first bad field, columns.size() for a wrong field count, or -1
/// when the row is good.
std::ptrdiff_t ParseCsvRow(std::string_view line, std::span<const Column* const> columns,
                           TickRecord& record) noexcept;

}  // namespace fhc::session
