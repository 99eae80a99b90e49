// Zero-phase low-pass used by the equation-error fit: a 4th-order Butterworth (two RBJ
// biquads with Q = 1/(2·cos(π/8)) and 1/(2·cos(3π/8)), bilinear transform pre-warped at
// the cut-off) run forward and backward, so the magnitude is |H|² (−6 dB at the cut-off)
// and the phase is exactly zero: filtered regressors and filtered volts stay aligned.
// Both ends are padded with an odd reflection of the signal so the start-up transient
// falls in the padding.
#pragma once

#include <vector>

namespace fhc::ident {

/// Filter `x` sampled at `sample_rate` [Hz] with cut-off `cutoff` [Hz] (< sample_rate/2).
std::vector<double> ZeroPhaseLowPass(const std::vector<double>& x, double cutoff,
                                     double sample_rate);

}  // namespace fhc::ident
