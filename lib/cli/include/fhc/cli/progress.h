// Progress on stderr for long work. On a terminal it redraws one line ("label [#####   ] 42%
// 3.1 s"), at most ~10 times per second; when stderr is not a terminal it prints a plain
// line at every 10% step so logs stay readable; in quiet mode it prints nothing.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace fhc::cli {

class ProgressBar {
 public:
  enum class Mode { kAuto, kTerminal, kPlain, kSilent };
  ProgressBar(std::string label, std::uint64_t total, Mode mode = Mode::kAuto);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Report absolute progress (0..total). Cheap when nothing needs drawing.
  void Update(std::uint64_t done);
  /// Optional short status after the percentage ("iter 12, cost 3.2e-4").
  void SetStatus(std::string status);
  /// Draw 100% and end the line (idempotent; the destructor calls it).
  void Finish();

 private:
  void Draw(bool force);
  std::string label_;
  std::string status_;
  std::uint64_t total_;
  std::uint64_t done_ = 0;
  Mode mode_;
  int last_decile_ = -1;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace fhc::cli
