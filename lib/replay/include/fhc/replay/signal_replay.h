// Signal replay: the logged errors through another coordinator. Per tick and
// axis the coordinator sees what it saw during the session — e_A as logged (eq. 6) and
// e_i = x_i − x_i^d from the logged cuff and taught positions (eq. 1), computed exactly as
// the control loop computes it — and answers what it would have commanded: R1, R2, the
// switch state and the shifted references x_ref,i = x_i^d + R_i. The plant does not
// respond: every measured column stays as logged. With the session's own coordinator and
// parameters the output equals the logged R, engagement and x_ref bit for bit.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "fhc/coord/coordinator.h"
#include "fhc/session/record.h"

namespace fhc::replay {

/// One replayed run's coordinator, fed the logged records one at a time (a stream of any
/// length): Step(in) is `in` with coord.r1/r2/engaged and robot[i].xref replaced by what a
/// fresh (disengaged) coordinator of `type` with `params` produces on the records so far.
/// Throws fhc::Error(kConfig) for invalid parameters, on construction. `timing` (the session's
/// period and IMC λ, experiment::CoordinatorTimingFor) is needed by the predictive coordinator
/// only; without it that one is refused.
class SignalReplayer {
 public:
  SignalReplayer(coord::CoordinatorType type, const coord::CoordinatorParams<double>& params,
                 const coord::LoopTiming& timing = {})
      : coordinator_(type, params, timing) {}

  session::TickRecord Step(const session::TickRecord& in) {
    session::TickRecord r = in;
    for (std::size_t a = 0; a < 2; ++a) {
      // Eq. 1 with the same operands and operation order as Coordinator::Step, so the
      // per-axis inputs are the bits the loop fed the coordinator.
      const double e1 = r.robot[0].x[a] - r.robot[0].xd[a];
      const double e2 = r.robot[1].x[a] - r.robot[1].xd[a];
      const coord::AxisOutput<double> o =
          coordinator_.StepAxis(static_cast<int>(a), r.coord.e_a[a], e1, e2);
      r.coord.r1[a] = o.r1;
      r.coord.r2[a] = o.r2;
      r.coord.engaged[a] = o.engaged ? 1 : 0;
      r.robot[0].xref[a] = r.robot[0].xd[a] + o.r1;
      r.robot[1].xref[a] = r.robot[1].xd[a] + o.r2;
    }
    return r;
  }

 private:
  coord::Coordinator coordinator_;
};

/// Tick by tick: `each(const session::TickRecord&)` receives every logged record replayed
/// (SignalReplayer::Step), in log order, in one scratch record (nothing is kept per tick,
/// so a summary-only replay costs the coordinator and the callback). Throws
/// fhc::Error(kConfig) for invalid parameters, before the first record.
template <typename Each>
void ReplaySignalEach(std::span<const session::TickRecord> logged, coord::CoordinatorType type,
                      const coord::CoordinatorParams<double>& params, Each&& each,
                      const coord::LoopTiming& timing = {}) {
  SignalReplayer replayer(type, params, timing);
  for (const session::TickRecord& in : logged) {
    const session::TickRecord r = replayer.Step(in);
    each(r);
  }
}

/// The replayed records of ReplaySignalEach, all kept (for a run that writes samples.csv).
std::vector<session::TickRecord> ReplaySignal(std::span<const session::TickRecord> logged,
                                              coord::CoordinatorType type,
                                              const coord::CoordinatorParams<double>& params,
                                              const coord::LoopTiming& timing = {});

}  // namespace fhc::replay
