// The safety supervisor on synthetic ticks: each check fires in exactly the tick its
// condition first holds (and not on values just inside the limit), the first cause in the
// documented order wins, a trip latches until Reset, and Check does not allocate.
#include "fhc/rig/supervisor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <functional>
#include <limits>

#include "alloc_counter.h"
#include "fhc/rig/sim_daq.h"
#include "fhc/rig/sim_run.h"

namespace fhc::rig {
namespace {

// A stream of ticks at 1 kHz: joints at fixed angles inside their ranges, counts that
// change every tick (a live potentiometer), the drives at 5 V. `edit` changes tick k.
struct Tick {
  daq::DaqReading reading;
  session::TickRecord record{};
  TickStatus status{};
  SupervisorInput input;
};
using Edit = std::function<void(long k, Tick& t)>;

class Stream {
 public:
  Stream()
      : setup_(experiment::DefaultControlSetup(model::DefaultRigParams())),
        channels_(experiment::SimChannelMap(model::DefaultRigParams())),
        supervisor_(limits_, setup_, channels_) {}

  // Runs up to `ticks` ticks; returns the tick of the trip, or -1.
  long Run(long ticks, const Edit& edit) {
    for (long k = 0; k < ticks; ++k) {
      Tick t;
      t.record.tick = k;
      t.record.t = static_cast<double>(k) * 1e-3;
      for (int j = 0; j < 4; ++j) {
        t.reading.counts[static_cast<std::size_t>(j)] = 8000 + static_cast<std::int32_t>(k % 2) + j;
        t.record.robot[static_cast<std::size_t>(j / 2)].q[static_cast<std::size_t>(j % 2)] =
            0.3 + 0.1 * j;
        t.record.robot[static_cast<std::size_t>(j / 2)].u[static_cast<std::size_t>(j % 2)] = 5.0;
      }
      t.input.reading = &t.reading;
      t.input.record = &t.record;
      t.input.status = &t.status;
      if (edit) edit(k, t);
      if (supervisor_.Check(t.input)) return k;
    }
    return -1;
  }
  experiment::SafetyLimits limits_;
  experiment::ControlSetup setup_;
  daq::DaqChannelMap channels_;
  SafetySupervisor supervisor_;
};

double& Q(Tick& t, int j) {
  return t.record.robot[static_cast<std::size_t>(j / 2)].q[static_cast<std::size_t>(j % 2)];
}
double& Volts(Tick& t, int j) {
  return t.record.robot[static_cast<std::size_t>(j / 2)].u[static_cast<std::size_t>(j % 2)];
}

TEST(Supervisor, QuietStreamNeverTrips) {
  Stream s;
  EXPECT_EQ(s.Run(2000, {}), -1);
}

TEST(Supervisor, AdcRailTripsInTheTickAndNotOneCountInside) {
  Stream s;
  // 16383 − 2 is the rail; 16383 − 3 is a legal reading.
  EXPECT_EQ(s.Run(100,
                  [](long k, Tick& t) {
                    if (k >= 40) t.reading.counts[3] = 16383 - 3;
                  }),
            -1);
  Stream s2;
  EXPECT_EQ(s2.Run(100,
                   [](long k, Tick& t) {
                     if (k >= 40) t.reading.counts[3] = 16383 - 2;
                   }),
            40);
  EXPECT_EQ(s2.supervisor_.trip().cause, TripCause::kAdcRail);
  EXPECT_EQ(s2.supervisor_.trip().joint, 3);
  Stream s3;
  EXPECT_EQ(s3.Run(100,
                   [](long k, Tick& t) {
                     if (k >= 40) t.reading.counts[0] = 2;
                   }),
            40);
}

TEST(Supervisor, JumpTripsOnlyAboveTheStep) {
  Stream s;
  s.limits_.max_joint_speed = 100;  // isolate the jump check from the speed check
  s.supervisor_ = SafetySupervisor(s.limits_, s.setup_, s.channels_);
  EXPECT_EQ(s.Run(200,
                  [](long k, Tick& t) {
                    if (k >= 50) Q(t, 1) += 0.049;
                  }),
            -1);
  Stream s2;
  EXPECT_EQ(s2.Run(200,
                   [](long k, Tick& t) {
                     if (k >= 50) Q(t, 1) += 0.051;
                   }),
            50);
  EXPECT_EQ(s2.supervisor_.trip().cause, TripCause::kSensorJump);
  EXPECT_NEAR(s2.supervisor_.trip().value, 0.051, 1e-12);
}

TEST(Supervisor, FrozenSensorNeedsFrozenTimeWhileDriven) {
  // Counts frozen from tick 100: the run of "same as the previous tick" reaches 200 ticks
  // (frozen_time 0.2 s at 1 kHz) at tick 300.
  Stream s;
  EXPECT_EQ(s.Run(1000,
                  [](long k, Tick& t) {
                    if (k >= 100) t.reading.counts[2] = 9000;
                  }),
            300);
  EXPECT_EQ(s.supervisor_.trip().cause, TripCause::kSensorFrozen);
  // Not driven (|u| ≤ 2 V): a joint at rest may legitimately read the same code.
  Stream s2;
  EXPECT_EQ(s2.Run(1000,
                   [](long k, Tick& t) {
                     Volts(t, 2) = 2.0;
                     if (k >= 100) t.reading.counts[2] = 9000;
                   }),
            -1);
  // One changed reading restarts the run.
  Stream s3;
  EXPECT_EQ(s3.Run(1000,
                   [](long k, Tick& t) {
                     if (k >= 100) t.reading.counts[2] = k == 250 ? 9001 : 9000;
                   }),
            451);
}

TEST(Supervisor, JointRangeTripsInTheFirstTickOutside) {
  // Robot 2 joint 2: stops at ±2.6 rad, margin 0.1 rad: the limit is 2.5 rad.
  Stream s;
  s.limits_.max_joint_speed = 1e3;
  s.limits_.max_angle_step = 7;
  s.supervisor_ = SafetySupervisor(s.limits_, s.setup_, s.channels_);
  EXPECT_EQ(s.Run(200, [](long k, Tick& t) { Q(t, 3) = k < 60 ? 2.49 : 2.51; }), 60);
  EXPECT_EQ(s.supervisor_.trip().cause, TripCause::kJointRange);
  EXPECT_NEAR(s.supervisor_.trip().limit, 2.5, 1e-12);
}

TEST(Supervisor, JointSpeedOverTheWindow) {
  // A ramp at 4 rad/s from tick 50: over a 10-tick window the estimate is 0.4·m rad/s after
  // m ticks of ramp, above 3 rad/s first at m = 8 (3.2 rad/s; m = 7 gives 2.8).
  Stream s;
  EXPECT_EQ(s.Run(200,
                  [](long k, Tick& t) {
                    if (k > 50) Q(t, 0) += 4.0 * static_cast<double>(k - 50) * 1e-3;
                  }),
            58);
  EXPECT_EQ(s.supervisor_.trip().cause, TripCause::kJointSpeed);
  EXPECT_NEAR(s.supervisor_.trip().value, 3.2, 1e-9);
  // 2.9 rad/s forever: never.
  Stream s2;
  EXPECT_EQ(s2.Run(500, [](long k, Tick& t) { Q(t, 0) += 2.9 * static_cast<double>(k) * 1e-3; }),
            -1);
}

TEST(Supervisor, MotorVoltageAndNonFiniteCommands) {
  Stream s;
  EXPECT_EQ(s.Run(100,
                  [](long k, Tick& t) {
                    if (k == 30) Volts(t, 1) = -24.5;
                  }),
            30);
  EXPECT_EQ(s.supervisor_.trip().cause, TripCause::kMotorVoltage);
  Stream s2;
  EXPECT_EQ(s2.Run(100,
                   [](long k, Tick& t) {
                     if (k == 31) Volts(t, 0) = std::numeric_limits<double>::quiet_NaN();
                   }),
            31);
  Stream s3;
  EXPECT_EQ(s3.Run(100, [](long, Tick& t) { Volts(t, 0) = 24.0; }), -1);
}

TEST(Supervisor, TwistUsesTheEuclideanNormOfEA) {
  Stream s;  // (12, 10) mm: 15.6 mm > 15 mm
  EXPECT_EQ(s.Run(100,
                  [](long k, Tick& t) {
                    if (k >= 20) t.record.coord.e_a = {0.012, 0.010};
                  }),
            20);
  EXPECT_EQ(s.supervisor_.trip().cause, TripCause::kTwist);
  Stream s2;  // (10, 10) mm: 14.1 mm
  EXPECT_EQ(s2.Run(100, [](long, Tick& t) { t.record.coord.e_a = {0.010, 0.010}; }), -1);
}

TEST(Supervisor, OverrunBurstSignalAndDaqFault) {
  Stream s;
  EXPECT_EQ(s.Run(100, [](long k, Tick& t) { t.input.consecutive_overruns = k >= 10 ? 9 : 0; }),
            -1);
  Stream s2;
  EXPECT_EQ(s2.Run(100, [](long k, Tick& t) { t.input.consecutive_overruns = k >= 10 ? 10 : 0; }),
            10);
  EXPECT_EQ(s2.supervisor_.trip().cause, TripCause::kOverrunBurst);
  Stream s3;
  EXPECT_EQ(s3.Run(100,
                   [](long k, Tick& t) {
                     if (k == 5) t.input.stop_signal = SIGTERM;
                   }),
            5);
  EXPECT_EQ(s3.supervisor_.trip().cause, TripCause::kInterrupt);
  EXPECT_EQ(s3.supervisor_.trip().value, SIGTERM);
  Stream s4;
  EXPECT_EQ(s4.Run(100,
                   [](long k, Tick& t) {
                     if (k == 7) t.input.read_status = daq::DaqStatus::kHardwareError;
                   }),
            7);
  EXPECT_EQ(s4.supervisor_.trip().cause, TripCause::kDaqFault);
}

TEST(Supervisor, FirstCauseInOrderWinsAndTheTripLatches) {
  Stream s;
  EXPECT_EQ(s.Run(100,
                  [](long k, Tick& t) {
                    if (k == 20) {
                      t.reading.counts[1] = 0;           // adc_rail …
                      t.record.coord.e_a = {0.05, 0.0};  // … beats twist
                    }
                  }),
            20);
  EXPECT_EQ(s.supervisor_.trip().cause, TripCause::kAdcRail);
  // Latched: a clean tick still reports the trip, unchanged.
  Tick clean;
  clean.input.reading = &clean.reading;
  clean.input.record = &clean.record;
  for (auto& c : clean.reading.counts) c = 8000;
  EXPECT_TRUE(s.supervisor_.Check(clean.input));
  EXPECT_EQ(s.supervisor_.trip().tick, 20);
  s.supervisor_.Reset();
  EXPECT_FALSE(s.supervisor_.tripped());
}

TEST(Supervisor, UnreachableCommandTripsInTheTickTheLoopReportsIt) {
  Stream s;
  const model::ScaraGeometry& g = s.setup_.geometry[1];
  const Eigen::Vector2d far(g.base.x + 2.0, g.base.y);  // 2 m from robot 2's base
  EXPECT_EQ(s.Run(100,
                  [&](long k, Tick& t) {
                    if (k == 30) {
                      t.status.command_unreachable = true;
                      t.status.robot = 2;
                      t.status.point = far;
                      t.status.ik = model::IkStatus::kOutOfReach;
                    }
                  }),
            30);
  const Trip& trip = s.supervisor_.trip();
  EXPECT_EQ(trip.cause, TripCause::kCommandUnreachable);
  EXPECT_EQ(TripCauseName(trip.cause), "command_unreachable");
  EXPECT_EQ(trip.robot, 2);
  EXPECT_EQ(trip.joint, -1);
  EXPECT_DOUBLE_EQ(trip.value, 2.0);
  EXPECT_DOUBLE_EQ(trip.limit, g.l1 + g.l2);
  EXPECT_EQ(trip.x, far.x());
  EXPECT_EQ(trip.reason, "out of reach");
  // The taught point itself failing is its own cause.
  Stream s2;
  EXPECT_EQ(s2.Run(100,
                   [&](long k, Tick& t) {
                     if (k == 3) {
                       t.status.desired_unreachable = true;
                       t.status.robot = 2;
                       t.status.point = far;
                       t.status.ik = model::IkStatus::kOutOfReach;
                     }
                   }),
            3);
  EXPECT_EQ(s2.supervisor_.trip().cause, TripCause::kDesiredUnreachable);
  EXPECT_EQ(TripCauseName(s2.supervisor_.trip().cause), "desired_unreachable");
  // A joint-limit refusal says so.
  Stream s3;
  EXPECT_EQ(s3.Run(100,
                   [&](long k, Tick& t) {
                     if (k == 4) {
                       t.status.command_unreachable = true;
                       t.status.robot = 1;
                       t.status.ik = model::IkStatus::kOutsideJointLimits;
                     }
                   }),
            4);
  EXPECT_EQ(s3.supervisor_.trip().reason, "outside the joint limits");
  // No status (teach-in: no controller ran) is not checked.
  Stream s4;
  EXPECT_EQ(s4.Run(200, [](long, Tick& t) { t.input.status = nullptr; }), -1);
}

TEST(Supervisor, SensorCausesBeatAnUnreachableCommandInTheSameTick) {
  // A bad reading can make the Cartesian loop command nonsense; the root cause is named.
  Stream s;
  EXPECT_EQ(s.Run(100,
                  [](long k, Tick& t) {
                    if (k == 10) {
                      Q(t, 1) = 5.0;  // a jump (and out of range)
                      t.status.command_unreachable = true;
                      t.status.robot = 1;
                    }
                  }),
            10);
  EXPECT_EQ(s.supervisor_.trip().cause, TripCause::kSensorJump);
  Stream s2;
  EXPECT_EQ(s2.Run(100,
                   [](long k, Tick& t) {
                     if (k == 10) {
                       Volts(t, 0) = 100.0;  // motor_voltage comes after the reach check
                       t.status.command_unreachable = true;
                       t.status.robot = 1;
                     }
                   }),
            10);
  EXPECT_EQ(s2.supervisor_.trip().cause, TripCause::kCommandUnreachable);
}

TEST(Supervisor, CheckDoesNotAllocate) {
  Stream s;
  testing_alloc::StartCounting();
  const long trip = s.Run(3000, [](long k, Tick& t) {
    if (k == 2999) t.record.coord.e_a = {0.1, 0};
  });
  EXPECT_EQ(testing_alloc::StopCounting(), 0u);
  EXPECT_EQ(trip, 2999);
}

}  // namespace
}  // namespace fhc::rig
