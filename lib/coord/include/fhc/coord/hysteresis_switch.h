// The hysteresis controller of paper §3.1: it watches |e_A| and switches the error mapping on
// when the tolerance is exceeded, off when the error is back well inside it:
//   engage  when |e_A| >= ε,
//   release when |e_A| <= ε_off = h·ε,  0 <= h <= 1.
// Between the two thresholds the previous state holds, so noise around ε cannot chatter.
#pragma once

#include <cmath>

#include "fhc/core/status.h"
#include "fhc/fuzzy/scalar.h"
#include "fhc/fuzzy/spec.h"

namespace fhc::coord {

template <typename T = double>
class HysteresisSwitch {
 public:
  /// Throws fhc::Error(kConfig) unless epsilon > 0 and 0 <= release_ratio <= 1.
  HysteresisSwitch(const T& epsilon, const T& release_ratio)
      : epsilon_(epsilon), release_(epsilon * release_ratio) {
    const double e = fuzzy::ScalarValue(epsilon);
    const double h = fuzzy::ScalarValue(release_ratio);
    if (!(e > 0) || !std::isfinite(e)) {
      throw Error(ExitCode::kConfig, "hysteresis switch: epsilon must be positive, got " +
                                         fuzzy::FormatNumber(e) + " m");
    }
    if (!(h >= 0 && h <= 1)) {
      throw Error(ExitCode::kConfig, "hysteresis switch: release_ratio must be in [0, 1], got " +
                                         fuzzy::FormatNumber(h));
    }
  }

  /// Feed one sample of e_A; returns the state after it.
  bool Update(const T& e_a) noexcept {
    const T magnitude = e_a < T(0) ? T(-e_a) : e_a;
    if (engaged_) {
      if (magnitude <= release_) engaged_ = false;
    } else if (epsilon_ <= magnitude) {
      engaged_ = true;
    }
    return engaged_;
  }

  bool engaged() const noexcept { return engaged_; }
  void Reset() noexcept { engaged_ = false; }
  const T& epsilon() const noexcept { return epsilon_; }
  const T& release_threshold() const noexcept { return release_; }

 private:
  T epsilon_;
  T release_;
  bool engaged_ = false;
};

}  // namespace fhc::coord
