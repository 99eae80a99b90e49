// SI units inside fhc and in its sessions and configs (DESIGN §3). Human-facing tables,
// figures and the columns named *_mm (a sweep's summary.csv, plant.yaml's validation) show
// millimetres where the paper does. These helpers convert at those edges: mm <-> m,
// degrees <-> radians, rpm -> rad/s, and kPi.
#pragma once

#include <numbers>

namespace fhc {

inline constexpr double kPi = std::numbers::pi;

/// Millimetres -> metres (--epsilon and the other command-line lengths take mm). A
/// correctly rounded division, so "3" becomes exactly the double nearest 0.003: the same
/// bits as "3e-3" or "3 mm" in a config file (the binder converts with this function too),
/// and a replay with the logged ε compares |e_A| against the very threshold the session used.
constexpr double MmToM(double mm) { return mm / 1000.0; }
/// Metres -> millimetres (plots and tables).
constexpr double MToMm(double m) { return m * 1e3; }
constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }
/// Revolutions per minute -> rad/s (motor data sheets give rpm).
constexpr double RpmToRadPerS(double rpm) { return rpm * 2.0 * kPi / 60.0; }

}  // namespace fhc
