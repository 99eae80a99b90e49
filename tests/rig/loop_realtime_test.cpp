// The control tick is real-time code: noexcept and allocation-free (STYLE rule 5). A
// counting global operator new (this test binary only) proves the latter.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "fhc/model/rig.h"
#include "fhc/rig/sim_run.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace fhc::rig {
namespace {

TEST(ControlLoopRealtime, TickIsNoexceptAndAllocatesNothing) {
  const Exercise exercise = BuiltinExercise("combined_reach");
  const model::RigParams rig = RigForExercise(model::DefaultRigParams(), exercise);
  const control::Trajectory trajectory = MakeTrajectory(exercise, rig.arm, 1000.0);
  for (auto type : {coord::CoordinatorType::kNone, coord::CoordinatorType::kCrisp,
                    coord::CoordinatorType::kFuzzy}) {
    ControlSetup setup = DefaultControlSetup(rig);
    setup.coordinator = type;
    SimDaq daq(rig);
    ControlLoop loop(setup, trajectory);
    daq.plant().Reset(StartArmAngles(exercise, rig.arm, trajectory));
    daq::DaqConfig config;
    config.channels = SimDaq::MatchingChannelMap(rig);
    daq.Configure(config);
    daq.Activate();
    daq::DaqReading reading;
    session::TickRecord record;
    TickStatus status;
    static_assert(noexcept(loop.Step(reading, record, status)));
    daq.Read(reading);
    loop.Reset(reading);
    const long before = g_allocations.load();
    // 12 s: through the load change at 10 s, so the coordinators engage while counted.
    long engaged = 0;
    for (int k = 0; k < 12000; ++k) {
      daq.Read(reading);
      const daq::DaqCommand command = loop.Step(reading, record, status);
      FillTruth(daq.plant().truth(), record);
      daq.Write(command);
      engaged += record.coord.engaged[0] + record.coord.engaged[1];
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << coord::CoordinatorTypeName(type);
    if (type != coord::CoordinatorType::kNone) {
      EXPECT_GT(engaged, 0) << "the coordinator must have worked";
    }
  }
}

}  // namespace
}  // namespace fhc::rig

// The nothrow forms too (std::stable_sort's temporary buffer uses them): otherwise the
// sanitizer runtime's own nothrow new would be paired with the replaced delete above.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return ::operator new(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return ::operator new[](size);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p, const std::nothrow_t&) noexcept { ::operator delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { ::operator delete[](p); }
