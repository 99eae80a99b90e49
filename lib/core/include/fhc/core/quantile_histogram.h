// Quantiles of a stream of non-negative integers (loop timings in nanoseconds) in fixed
// memory: a capture of any length reports its latency and busy-time percentiles from the
// same ~450 KB per quantity instead of keeping 8 bytes per tick.
//
// Values below 2^16 (65.5 µs in ns) have a bin each, so their quantiles are exact. Above,
// each octave [2^e, 2^(e+1)) is cut into 2^10 equal bins (the layout of an HDR histogram),
// so a reported quantile is the lower edge of the bin holding the true one: at most 2^-10
// (0.1 %) below it, never above. The maximum is kept exactly.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fhc {

class QuantileHistogram {
 public:
  static constexpr int kExactBits = 16;  ///< values below 2^16 counted one by one
  static constexpr int kSubBits = 10;    ///< 2^10 bins per octave above
  static constexpr std::size_t kBins =
      (std::size_t{1} << kExactBits) + (63 - kExactBits) * (std::size_t{1} << kSubBits);

  QuantileHistogram() : counts_(kBins, 0) {}

  /// Counts one value (negative ones as 0: a monotonic clock gives none). Real-time safe:
  /// no allocation, no lock.
  void Add(std::int64_t value) noexcept {
    const std::uint64_t v = value > 0 ? static_cast<std::uint64_t>(value) : 0;
    ++counts_[Index(v)];
    ++count_;
    max_ = std::max(max_, v);
  }

  std::uint64_t count() const noexcept { return count_; }
  std::uint64_t max() const noexcept { return max_; }

  /// The value at rank ceil(p·n) − 1 (0-based) of the sorted values, p in (0, 1]: exact
  /// below 2^16, else the lower edge of its bin (within 0.1 % below); p = 1 gives max()
  /// exactly. 0 when nothing was added.
  std::uint64_t Quantile(double p) const noexcept {
    if (count_ == 0) return 0;
    const double wanted = std::ceil(p * static_cast<double>(count_));
    const std::uint64_t rank = std::min<std::uint64_t>(
        wanted < 1 ? 0 : static_cast<std::uint64_t>(wanted) - 1, count_ - 1);
    if (rank == count_ - 1) return max_;
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBins; ++i) {
      seen += counts_[i];
      if (seen > rank) return std::min(LowerEdge(i), max_);
    }
    return max_;
  }

 private:
  static std::size_t Index(std::uint64_t v) noexcept {
    if (v < (std::uint64_t{1} << kExactBits)) return static_cast<std::size_t>(v);
    const int e = std::bit_width(v) - 1;  // v in [2^e, 2^(e+1)), e >= kExactBits
    const std::uint64_t sub = (v >> (e - kSubBits)) - (std::uint64_t{1} << kSubBits);
    return (std::size_t{1} << kExactBits) +
           static_cast<std::size_t>(e - kExactBits) * (std::size_t{1} << kSubBits) +
           static_cast<std::size_t>(sub);
  }
  static std::uint64_t LowerEdge(std::size_t i) noexcept {
    if (i < (std::size_t{1} << kExactBits)) return i;
    const std::size_t above = i - (std::size_t{1} << kExactBits);
    const int e = kExactBits + static_cast<int>(above >> kSubBits);
    const std::uint64_t sub = above & ((std::size_t{1} << kSubBits) - 1);
    return ((std::uint64_t{1} << kSubBits) + sub) << (e - kSubBits);
  }

  std::vector<std::uint32_t> counts_;
  std::uint64_t count_ = 0;
  std::uint64_t max_ = 0;
};

}  // namespace fhc
