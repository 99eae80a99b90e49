#include "fhc/ident/filter.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "fhc/core/units.h"

namespace fhc::ident {
namespace {

struct Biquad {
  double b0, b1, b2, a1, a2;  // normalised by a0
};

Biquad LowPassSection(double w0, double q) {
  const double alpha = std::sin(w0) / (2.0 * q);
  const double c = std::cos(w0);
  const double a0 = 1.0 + alpha;
  return {(1.0 - c) / 2.0 / a0, (1.0 - c) / a0, (1.0 - c) / 2.0 / a0, -2.0 * c / a0,
          (1.0 - alpha) / a0};
}

// Direct form II transposed, starting at rest.
void Run(const Biquad& s, std::vector<double>& x) {
  double z1 = 0.0, z2 = 0.0;
  for (double& v : x) {
    const double y = s.b0 * v + z1;
    z1 = s.b1 * v - s.a1 * y + z2;
    z2 = s.b2 * v - s.a2 * y;
    v = y;
  }
}

}  // namespace

std::vector<double> ZeroPhaseLowPass(const std::vector<double>& x, double cutoff,
                                     double sample_rate) {
  const std::size_t n = x.size();
  if (n < 2) return x;
  const double w0 = 2.0 * kPi * cutoff / sample_rate;
  const std::array<Biquad, 2> sections = {
      LowPassSection(w0, 1.0 / (2.0 * std::cos(kPi / 8.0))),
      LowPassSection(w0, 1.0 / (2.0 * std::cos(3.0 * kPi / 8.0)))};
  // Padding: six time constants of the slowest pole (≈ 1/(2π·fc·0.38)) or the whole signal.
  const auto pad = static_cast<std::size_t>(std::min<double>(
      static_cast<double>(n - 1), std::ceil(6.0 * sample_rate / (2.0 * kPi * cutoff * 0.38))));
  std::vector<double> y;
  y.reserve(n + 2 * pad);
  for (std::size_t i = pad; i >= 1; --i) y.push_back(2.0 * x.front() - x[i]);
  y.insert(y.end(), x.begin(), x.end());
  for (std::size_t i = 1; i <= pad; ++i) y.push_back(2.0 * x.back() - x[n - 1 - i]);
  for (const Biquad& s : sections) Run(s, y);
  std::reverse(y.begin(), y.end());
  for (const Biquad& s : sections) Run(s, y);
  std::reverse(y.begin(), y.end());
  return std::vector<double>(y.begin() + static_cast<std::ptrdiff_t>(pad),
                             y.begin() + static_cast<std::ptrdiff_t>(pad + n));
}

}  // namespace fhc::ident
