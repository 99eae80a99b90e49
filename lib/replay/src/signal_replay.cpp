#include "fhc/replay/signal_replay.h"

#include <cstddef>

namespace fhc::replay {

std::vector<session::TickRecord> ReplaySignal(std::span<const session::TickRecord> logged,
                                              coord::CoordinatorType type,
                                              const coord::CoordinatorParams<double>& params) {
  coord::Coordinator coordinator(type, params);
  std::vector<session::TickRecord> out(logged.begin(), logged.end());
  for (session::TickRecord& r : out) {
    for (std::size_t a = 0; a < 2; ++a) {
      // Eq. 1 with the same operands and operation order as Coordinator::Step, so the
      // per-axis inputs are the bits the loop fed the coordinator.
      const double e1 = r.robot[0].x[a] - r.robot[0].xd[a];
      const double e2 = r.robot[1].x[a] - r.robot[1].xd[a];
      const coord::AxisOutput<double> o =
          coordinator.StepAxis(static_cast<int>(a), r.coord.e_a[a], e1, e2);
      r.coord.r1[a] = o.r1;
      r.coord.r2[a] = o.r2;
      r.coord.engaged[a] = o.engaged ? 1 : 0;
      r.robot[0].xref[a] = r.robot[0].xd[a] + o.r1;
      r.robot[1].xref[a] = r.robot[1].xd[a] + o.r2;
    }
  }
  return out;
}

}  // namespace fhc::replay
