#include "fhc/replay/signal_replay.h"

namespace fhc::replay {

std::vector<session::TickRecord> ReplaySignal(std::span<const session::TickRecord> logged,
                                              coord::CoordinatorType type,
                                              const coord::CoordinatorParams<double>& params,
                                              const coord::LoopTiming& timing) {
  std::vector<session::TickRecord> out;
  out.reserve(logged.size());
  ReplaySignalEach(
      logged, type, params, [&out](const session::TickRecord& r) { out.push_back(r); }, timing);
  return out;
}

}  // namespace fhc::replay
