// Columns of samples that a figure set streams out of a session, so fhc-plot's memory does
// not grow with the session: a column is appended a chunk at a time while the session is
// read once, kept in memory while it is short (kInMemoryValues) and beyond that in an
// unnamed temporary file ($TMPDIR, O_TMPFILE: nothing is left behind, whatever ends the
// process), and handed back a chunk at a time as often as the layout asks.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "fhc/plot/figure.h"

namespace fhc::plot {

class SampleColumn {
 public:
  /// Values kept in memory before the column moves to its temporary file (512 KiB).
  static constexpr std::size_t kInMemoryValues = 64 * 1024;
  /// Values handed out per chunk.
  static constexpr std::size_t kChunkValues = 8 * 1024;

  SampleColumn() = default;
  ~SampleColumn();
  SampleColumn(const SampleColumn&) = delete;
  SampleColumn& operator=(const SampleColumn&) = delete;

  /// Appends values. Errors: fhc::Error kIoError (the temporary file cannot be made or
  /// written, naming its directory and why).
  void Append(std::span<const double> values);
  void Append(double value) { Append(std::span<const double>(&value, 1)); }
  std::size_t size() const { return size_; }
  /// Values [offset, offset + out.size()) into out. Errors: kIoError.
  void Read(std::size_t offset, std::span<double> out) const;

 private:
  void Spill();
  std::vector<double> memory_;
  std::vector<double> pending_;  // values not yet written to the file
  int fd_ = -1;
  std::size_t size_ = 0;
};

/// A series whose x and y are two columns of equal length.
class ColumnSeries : public SeriesSamples {
 public:
  ColumnSeries(std::shared_ptr<const SampleColumn> x, std::shared_ptr<const SampleColumn> y)
      : x_(std::move(x)), y_(std::move(y)) {}
  void ForEachChunk(const ChunkFn& fn) const override;

 private:
  std::shared_ptr<const SampleColumn> x_, y_;
};

}  // namespace fhc::plot
