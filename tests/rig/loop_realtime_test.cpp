// The control tick is real-time code: noexcept and allocation-free (STYLE rule 5). A
// counting global operator new (tests/support/alloc_counter.cpp) proves the latter.
#include <gtest/gtest.h>

#include <new>

#include "alloc_counter.h"
#include "fhc/experiment/capture_config.h"
#include "fhc/model/rig.h"
#include "fhc/rig/sim_run.h"

namespace fhc::rig {
namespace {

TEST(ControlLoopRealtime, TickIsNoexceptAndAllocatesNothing) {
  const experiment::Exercise exercise = experiment::BuiltinExercise("combined_reach");
  const model::RigParams rig = experiment::RigForExercise(model::DefaultRigParams(), exercise);
  const control::Trajectory trajectory = experiment::MakeTrajectory(exercise, rig.arm, 1000.0);
  for (auto type : {coord::CoordinatorType::kNone, coord::CoordinatorType::kCrisp,
                    coord::CoordinatorType::kFuzzy, coord::CoordinatorType::kPredictive}) {
    experiment::ControlSetup setup = experiment::DefaultControlSetup(rig);
    setup.coordinator = type;
    SimDaq daq(rig);
    ControlLoop loop(setup, trajectory);
    daq.plant().Reset(experiment::StartArmAngles(exercise, rig.arm, trajectory));
    daq::DaqConfig config;
    config.channels = experiment::SimChannelMap(rig);
    daq.Configure(config);
    daq.Activate();
    daq::DaqReading reading;
    session::TickRecord record;
    TickStatus status;
    static_assert(noexcept(loop.Step(reading, record, status)));
    daq.Read(reading);
    loop.Reset(reading);
    testing_alloc::StartCounting();
    // 12 s: through the load change at 10 s, so the coordinators engage while counted.
    long engaged = 0;
    for (int k = 0; k < 12000; ++k) {
      daq.Read(reading);
      const daq::DaqCommand command = loop.Step(reading, record, status);
      FillTruth(daq.plant().truth(), record);
      daq.Write(command);
      engaged += record.coord.engaged[0] + record.coord.engaged[1];
    }
    EXPECT_EQ(testing_alloc::StopCounting(), 0u) << coord::CoordinatorTypeName(type);
    if (type != coord::CoordinatorType::kNone) {
      EXPECT_GT(engaged, 0) << "the coordinator must have worked";
    }
  }
}

}  // namespace
}  // namespace fhc::rig
