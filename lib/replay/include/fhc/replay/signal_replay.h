// Signal replay: the logged errors through another coordinator. Per tick and
// axis the coordinator sees what it saw during the session — e_A as logged (eq. 6) and
// e_i = x_i − x_i^d from the logged cuff and taught positions (eq. 1), computed exactly as
// the control loop computes it — and answers what it would have commanded: R1, R2, the
// switch state and the shifted references x_ref,i = x_i^d + R_i. The plant does not
// respond: every measured column stays as logged. With the session's own coordinator and
// parameters the output equals the logged R, engagement and x_ref bit for bit.
#pragma once

#include <span>
#include <vector>

#include "fhc/coord/coordinator.h"
#include "fhc/session/record.h"

namespace fhc::replay {

/// The logged records with coord.r1/r2/engaged and robot[i].xref replaced by what a fresh
/// (disengaged) coordinator of `type` with `params` produces on them. Throws
/// fhc::Error(kConfig) for invalid parameters.
std::vector<session::TickRecord> ReplaySignal(std::span<const session::TickRecord> logged,
                                              coord::CoordinatorType type,
                                              const coord::CoordinatorParams<double>& params);

}  // namespace fhc::replay
