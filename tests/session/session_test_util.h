// Records for tests, filled through the struct's own members (not through the column table,
// which is what the tests check).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include "fhc/session/record.h"

namespace fhc::session::testing_util {

/// Call fd(double&) / fi(int64&) on every field of the record.
template <class FD, class FI>
void ForEachField(TickRecord& r, FD fd, FI fi) {
  fd(r.t);
  fi(r.tick);
  for (RobotRecord& robot : r.robot) {
    for (double& v : robot.q) fd(v);
    for (std::int64_t& v : robot.counts) fi(v);
    for (double& v : robot.qref) fd(v);
    for (double& v : robot.u) fd(v);
    for (double& v : robot.x) fd(v);
    for (double& v : robot.xd) fd(v);
    for (double& v : robot.xref) fd(v);
  }
  for (double& v : r.coord.e_a) fd(v);
  for (double& v : r.coord.r1) fd(v);
  for (double& v : r.coord.r2) fd(v);
  for (std::int64_t& v : r.coord.engaged) fi(v);
  fd(r.loop.latency_us);
  fd(r.loop.busy_us);
  fi(r.loop.overruns);
  fi(r.loop.fault);
  for (auto& robot : r.truth.q) {
    for (double& v : robot) fd(v);
  }
  for (auto& robot : r.truth.tau) {
    for (double& v : robot) fd(v);
  }
  for (double& v : r.truth.arm_q) fd(v);
}

/// Every field a different value (1.5, 2, 3.5, ...), so a column pointing at the wrong
/// field shows.
inline TickRecord DistinctRecord() {
  TickRecord r;
  int k = 1;
  ForEachField(
      r, [&](double& v) { v = k++ + 0.5; }, [&](std::int64_t& v) { v = k++; });
  return r;
}

/// A double that stresses text round trips: any bit pattern (NaNs canonicalised to the two
/// quiet NaNs x86 produces, whose sign survives the text form), or a special value.
inline double AdversarialDouble(std::mt19937_64& rng) {
  constexpr double kSpecial[] = {0.0,
                                 -0.0,
                                 std::numeric_limits<double>::infinity(),
                                 -std::numeric_limits<double>::infinity(),
                                 std::numeric_limits<double>::quiet_NaN(),
                                 -std::numeric_limits<double>::quiet_NaN(),
                                 std::numeric_limits<double>::denorm_min(),
                                 -std::numeric_limits<double>::denorm_min(),
                                 std::numeric_limits<double>::min(),
                                 std::numeric_limits<double>::max(),
                                 -std::numeric_limits<double>::max(),
                                 0.1,
                                 1.0 / 3.0};
  const std::uint64_t pick = rng();
  double v;
  switch (pick % 4) {
    case 0:
      v = kSpecial[(pick >> 8) % std::size(kSpecial)];
      break;
    case 1: {  // denormal with random mantissa
      const std::uint64_t bits = (rng() & 0x000FFFFFFFFFFFFFull) | (pick & (1ull << 63));
      std::memcpy(&v, &bits, sizeof v);
      break;
    }
    case 2:  // values like the rig's: small, many digits
      v = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
      break;
    default: {
      const std::uint64_t bits = rng();
      std::memcpy(&v, &bits, sizeof v);
      break;
    }
  }
  if (std::isnan(v)) {
    v = std::signbit(v) ? -std::numeric_limits<double>::quiet_NaN()
                        : std::numeric_limits<double>::quiet_NaN();
  }
  return v;
}

inline std::int64_t AdversarialInteger(std::mt19937_64& rng) {
  const std::uint64_t pick = rng();
  switch (pick % 4) {
    case 0:
      return std::numeric_limits<std::int64_t>::min();
    case 1:
      return std::numeric_limits<std::int64_t>::max();
    case 2:
      return static_cast<std::int64_t>(pick % 16384);  // ADC-like
    default:
      return static_cast<std::int64_t>(rng());
  }
}

inline TickRecord RandomRecord(std::mt19937_64& rng) {
  TickRecord r;
  ForEachField(
      r, [&](double& v) { v = AdversarialDouble(rng); },
      [&](std::int64_t& v) { v = AdversarialInteger(rng); });
  return r;
}

/// RandomRecord as a readable session holds it: every double finite (a non-finite draw is
/// replaced by another adversarial finite one: denormals, ±max, many digits) and the time of
/// row `index` advancing (ReadSession refuses NaN/Inf and time that does not increase).
inline TickRecord FiniteRandomRecord(std::mt19937_64& rng, int index) {
  TickRecord r;
  ForEachField(
      r,
      [&](double& v) {
        do v = AdversarialDouble(rng);
        while (!std::isfinite(v));
      },
      [&](std::int64_t& v) { v = AdversarialInteger(rng); });
  r.t = index * 1e-3;
  return r;
}

}  // namespace fhc::session::testing_util
