// The core's evaluation paths allocate nothing on the heap.
#include <gtest/gtest.h>

#include <array>

#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/core/forward_simulation.hpp"
#include "dmoc/diagnostics/allocation_counter.hpp"

namespace {

using dmoc::Knot;
using dmoc::Vector2;
using dmoc::Vector3;

template <class Work>
long allocations_during(Work&& work) {
  const long before = dmoc::diagnostics::allocation_count();
  work();
  return dmoc::diagnostics::allocation_count() - before;
}

TEST(Allocation, CounterSeesAllocations) {
  // The counter is live: a vector allocation is seen (so zero below means zero).
  static void* volatile sink = nullptr;
  const long seen = allocations_during([] {
    sink = ::operator new(64);
    ::operator delete(sink);
    std::vector<double> v(100);
    sink = v.data();
  });
  EXPECT_EQ(seen, 2);
  if (dmoc::diagnostics::counts_malloc()) {
    const long c_seen = allocations_during([] {
      void* volatile p = std::malloc(64);
      std::free(p);
    });
    EXPECT_EQ(c_seen, 1);
  }
}

template <class Map>
void expect_core_paths_allocate_nothing() {
  dmoc::HelicopterParameters vehicle;
  std::array<Knot, 3> knots;
  for (int j = 0; j < 3; ++j) {
    knots[j].R = dmoc::so3::cay(Vector3(0.1 * j, -0.2, 0.3));
    knots[j].p = Vector3(j, 0.5 * j, 0.1);
    knots[j].u = Vector2(9.0 + j, 0.2);
    knots[j].alpha = Vector2(0.1, -0.05 * j);
  }
  const Vector3 Omega_previous(0.5, -0.3, 0.2), Omega(0.4, -0.2, 0.3);
  dmoc::StageResiduals residuals;
  dmoc::StageJacobians jacobians;
  dmoc::StepResult step;
  std::array<Knot, 41> trajectory;
  std::array<Vector3, 40> trajectory_Omega;
  for (Knot& knot : trajectory)
    knot.u = Vector2(9.8, 0.1);
  trajectory_Omega[0] = Omega;
  dmoc::ContinuousState state, next;
  dmoc::SimulationReport report;

  const long count = allocations_during([&] {
    for (int repeat = 0; repeat < 10; ++repeat) {
      EXPECT_EQ(dmoc::evaluate_stage<Map>(vehicle, knots[0], knots[1], knots[2], Omega_previous,
                                          Omega, 0.05, residuals, &jacobians),
                dmoc::Status::ok);
      EXPECT_EQ(dmoc::evaluate_stage<Map>(vehicle, knots[0], knots[1], knots[2], Omega_previous,
                                          Omega, 0.05, residuals),
                dmoc::Status::ok);
      EXPECT_EQ(dmoc::forward_step<Map>(vehicle, knots[0], knots[1], knots[2].u, knots[2].alpha,
                                        Omega_previous, 0.05, {}, step),
                dmoc::Status::ok);
      EXPECT_EQ(dmoc::simulate<Map>(vehicle, trajectory, trajectory_Omega, 0.05, {}, &report),
                dmoc::Status::ok);
      EXPECT_EQ(dmoc::rk4_step(vehicle, state, {}, {}, {}, 0.001, true, next), dmoc::Status::ok);
      // Error paths allocate nothing either.
      EXPECT_EQ(dmoc::evaluate_stage<Map>(vehicle, knots[0], knots[1], knots[2], Omega_previous,
                                          Omega, -1.0, residuals, &jacobians),
                dmoc::Status::invalid_time_step);
    }
  });
  EXPECT_EQ(count, 0) << Map::name;
}

TEST(Allocation, CayleyPathsAllocateNothing) {
  expect_core_paths_allocate_nothing<dmoc::Cayley>();
}
TEST(Allocation, ExponentialPathsAllocateNothing) {
  expect_core_paths_allocate_nothing<dmoc::Exponential>();
}

}  // namespace
