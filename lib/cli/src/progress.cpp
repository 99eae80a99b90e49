#include "fhc/cli/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace fhc::cli {

ProgressBar::ProgressBar(std::string label, std::uint64_t total, Mode mode)
    : label_(std::move(label)), total_(std::max<std::uint64_t>(total, 1)), mode_(mode) {
  if (mode_ == Mode::kAuto) mode_ = isatty(STDERR_FILENO) ? Mode::kTerminal : Mode::kPlain;
  start_ = std::chrono::steady_clock::now();
  last_draw_ = start_ - std::chrono::seconds(1);
}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(std::uint64_t done) {
  done_ = std::min(done, total_);
  Draw(false);
}

void ProgressBar::SetStatus(std::string status) { status_ = std::move(status); }

void ProgressBar::Finish() {
  if (finished_) return;
  done_ = total_;
  Draw(true);
  if (mode_ == Mode::kTerminal) std::fputc('\n', stderr);
  finished_ = true;
}

void ProgressBar::Draw(bool force) {
  if (mode_ == Mode::kSilent || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  const double fraction = static_cast<double>(done_) / static_cast<double>(total_);
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (mode_ == Mode::kPlain) {
    const int decile = static_cast<int>(fraction * 10.0);
    if (decile == last_decile_) return;  // one line per 10% step, no repeats
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %3d%% (%.1f s)%s%s\n", label_.c_str(), decile * 10, elapsed,
                 status_.empty() ? "" : "  ", status_.c_str());
    return;
  }
  if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, ' ');
  std::fprintf(stderr, "\r%s [%s] %3d%% %.1f s%s%s\x1b[K", label_.c_str(), bar.c_str(),
               static_cast<int>(fraction * 100.0), elapsed, status_.empty() ? "" : "  ",
               status_.c_str());
  std::fflush(stderr);
}

}  // namespace fhc::cli
