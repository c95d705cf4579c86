// Core benchmarks: one forward step, one stage's three residuals with all Jacobian blocks,
// and the Cayley map against the exponential map.
#include <benchmark/benchmark.h>

#include <random>

#include "dmoc/core/forward_simulation.hpp"

namespace {

using dmoc::Knot;
using dmoc::Vector2;
using dmoc::Vector3;

struct StagePoint {
  dmoc::HelicopterParameters vehicle;
  Knot previous, current, next;
  Vector3 Omega_previous, Omega;
  double h = 0.05;
};

StagePoint make_point() {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  auto vector3 = [&] { return Vector3(uniform(random), uniform(random), uniform(random)); };
  StagePoint s;
  Knot* knots[3] = {&s.previous, &s.current, &s.next};
  for (Knot* knot : knots) {
    knot->R = dmoc::so3::cay(vector3());
    knot->p = 3.0 * vector3();
    knot->u = Vector2(9.8 + uniform(random), uniform(random));
    knot->alpha = 0.3 * Vector2(uniform(random), uniform(random));
  }
  s.Omega_previous = vector3();
  s.Omega = vector3();
  return s;
}

template <class Map>
void BM_Stage(benchmark::State& state) {
  const StagePoint s = make_point();
  dmoc::StageResiduals residuals;
  dmoc::StageJacobians jacobians;
  for (auto _ : state) {
    benchmark::DoNotOptimize(dmoc::evaluate_stage<Map>(s.vehicle, s.previous, s.current, s.next,
                                                       s.Omega_previous, s.Omega, s.h, residuals,
                                                       &jacobians));
    benchmark::ClobberMemory();
  }
}

template <class Map>
void BM_StageResidualsOnly(benchmark::State& state) {
  const StagePoint s = make_point();
  dmoc::StageResiduals residuals;
  for (auto _ : state) {
    benchmark::DoNotOptimize(dmoc::evaluate_stage<Map>(s.vehicle, s.previous, s.current, s.next,
                                                       s.Omega_previous, s.Omega, s.h, residuals));
    benchmark::ClobberMemory();
  }
}

template <class Map>
void BM_ForwardStep(benchmark::State& state) {
  dmoc::HelicopterParameters vehicle;
  const double h = 0.05;
  Knot previous, current;
  Vector3 Omega(1.0, 2.0, -0.5);
  current.R = Map::tau(h * Omega);
  previous.u = current.u = Vector2(9.8, 0.1);
  dmoc::StepResult step;
  for (auto _ : state) {
    benchmark::DoNotOptimize(dmoc::forward_step<Map>(vehicle, previous, current, current.u,
                                                     current.alpha, Omega, h, {}, step));
    previous = current;
    current.R = step.R_next;
    current.p = step.p_next;
    Omega = step.Omega;
  }
}

template <class Map>
void BM_Map(benchmark::State& state) {
  Vector3 x(0.1, -0.2, 0.05);
  for (auto _ : state) {
    const dmoc::Matrix3 Q = Map::tau(x);
    benchmark::DoNotOptimize(Q);
    x += 1e-9 * Map::tau_inverse(Q);
  }
}

}  // namespace

BENCHMARK(BM_Stage<dmoc::Cayley>);
BENCHMARK(BM_Stage<dmoc::Exponential>);
BENCHMARK(BM_StageResidualsOnly<dmoc::Cayley>);
BENCHMARK(BM_StageResidualsOnly<dmoc::Exponential>);
BENCHMARK(BM_ForwardStep<dmoc::Cayley>);
BENCHMARK(BM_ForwardStep<dmoc::Exponential>);
BENCHMARK(BM_Map<dmoc::Cayley>);
BENCHMARK(BM_Map<dmoc::Exponential>);

BENCHMARK_MAIN();
