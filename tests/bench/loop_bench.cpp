// SPDX-License-Identifier: Apache-2.0
// Cost of one control step, on board and in the plant, on the paper's
// complete mission (google-benchmark). Run: build/tests/bench/shoal_bench.
// The counter "x_realtime" says how many times faster than real time that
// part of the loop could run; compare figures as ratios within one run (the
// machine is shared and noisy).
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "channel/channel.hpp"
#include "control/consensus.hpp"
#include "control/onboard_controller.hpp"
#include "scenario/onboard_config.hpp"
#include "scenario/scenario.hpp"
#include "sim/world.hpp"

namespace {

using namespace shoal;

/// The complete mission flown for `warm_s` seconds, so the benchmarks see a
/// converged formation with trained weights, not the zero start state.
struct Mission {
  explicit Mission(double warm_s, const std::string& name = "paper-complete")
      : scenario(LoadScenario(SHOAL_SCENARIOS_DIR "/" + name + ".yaml")), world(scenario) {
    for (const VehicleSpec& v : scenario.vehicles)
      drones.push_back(std::make_unique<OnboardController>(MakeOnboardConfig(scenario, v.id)));
    outs.resize(drones.size());
    const auto steps = static_cast<std::uint64_t>(warm_s / world.control_period());
    for (std::uint64_t k = 0; k < steps; ++k) Step();
  }
  void Step() {
    for (int i = 0; i < world.size(); ++i) {
      world.Measure(i, m);
      drones[i]->Step(m, outs[i]);
      if (outs[i].send_acoustic) world.SendAcoustic(i, outs[i].acoustic);
      world.SetCommand(i, outs[i].tau, outs[i].tau_z);
    }
    world.Advance();
  }
  Scenario scenario;
  World world;
  std::vector<std::unique_ptr<OnboardController>> drones;
  std::vector<OnboardOutput> outs;
  Measurement m;
};

/// "x_realtime": simulated seconds per second of CPU if this were all the
/// loop did (one iteration = one control period); 1 / x_realtime is the
/// share of the period's budget it uses.
void SetBudget(benchmark::State& state, double period_s) {
  state.counters["x_realtime"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * period_s, benchmark::Counter::kIsRate);
}

// One follower's on-board step (DANNC eq. 28 with avoidance, two neighbours).
void BM_FollowerStep(benchmark::State& state) {
  Mission mission(60.0);
  mission.world.Measure(1, mission.m);
  OnboardController& c = *mission.drones[1];
  OnboardOutput out;
  for (auto _ : state) {
    c.Step(mission.m, out);
    benchmark::DoNotOptimize(out.tau);
  }
  SetBudget(state, mission.world.control_period());
}
BENCHMARK(BM_FollowerStep);

// The leader's step (reference, detour, passage latch).
void BM_LeaderStep(benchmark::State& state) {
  Mission mission(60.0);
  mission.world.Measure(0, mission.m);
  OnboardController& c = *mission.drones[0];
  OnboardOutput out;
  for (auto _ : state) {
    c.Step(mission.m, out);
    benchmark::DoNotOptimize(out.tau);
  }
  SetBudget(state, mission.world.control_period());
}
BENCHMARK(BM_LeaderStep);

/// The plant's share of one control period of `name` after `warm_s`
/// seconds: every vehicle's measurement, then the integration.
void PlantPeriod(benchmark::State& state, double warm_s, const std::string& name) {
  Mission mission(warm_s, name);
  Measurement m;
  for (auto _ : state) {
    for (int i = 0; i < mission.world.size(); ++i) mission.world.Measure(i, m);
    mission.world.Advance();
    benchmark::DoNotOptimize(m);
  }
  SetBudget(state, mission.world.control_period());
}

// The plant's share of one control period: 3 measurements and 10 RK4
// substeps per vehicle.
void BM_PlantPeriod(benchmark::State& state) { PlantPeriod(state, 60.0, "paper-complete"); }
BENCHMARK(BM_PlantPeriod);

// The whole closed loop of the 3-drone mission for one period, in one process.
void BM_ClosedLoopPeriod(benchmark::State& state) {
  Mission mission(60.0);
  for (auto _ : state) mission.Step();
  SetBudget(state, mission.world.control_period());
}
BENCHMARK(BM_ClosedLoopPeriod);

// The plant's period with the 6-DOF BlueROV2 Heavy (bluerov2-depth, mid-dive):
// 3 measurements and 10 RK4 substeps of the 12-state model per vehicle, each
// with the autopilot's levelling and the 8-thruster allocation. Compare with
// BM_PlantPeriod (3-DOF) in the same run.
void BM_PlantPeriod6Dof(benchmark::State& state) { PlantPeriod(state, 100.0, "bluerov2-depth"); }
BENCHMARK(BM_PlantPeriod6Dof);

// The plant's period for the 30-drone grid mid-way through its change into a
// column: 30 measurements, each camera image (every fifth step: 50 Hz
// control, 10 Hz camera) with every vehicle in view — 29 observations per
// drone, not only its two graph neighbours — and the sonar's hulls.
void BM_PlantPeriod30(benchmark::State& state) { PlantPeriod(state, 150.0, "grid-30-column"); }
BENCHMARK(BM_PlantPeriod30);

// One follower's step in the 30-drone grid mid-way through its change into a
// column (δ(t) and δ̇(t) of the schedule, two neighbours, and every vehicle
// it sees in the avoidance term).
void BM_FollowerStepShapeChange(benchmark::State& state) {
  Mission mission(150.0, "grid-30-column");
  mission.world.Measure(29, mission.m);
  OnboardController& c = *mission.drones[29];
  OnboardOutput out;
  for (auto _ : state) {
    c.Step(mission.m, out);
    benchmark::DoNotOptimize(out.tau);
  }
  SetBudget(state, mission.world.control_period());
}
BENCHMARK(BM_FollowerStepShapeChange);

// Gain design at configuration time (eq. 15), for scale.
void BM_CareSolve(benchmark::State& state) {
  const Vector3d mass(12.81, 20.01, 0.12);
  const Vector6d q = Vector6d::Ones();
  for (auto _ : state) {
    ConsensusGains gains = ComputeConsensusGains(mass, q);
    benchmark::DoNotOptimize(gains);
  }
}
BENCHMARK(BM_CareSolve);

// One sample through a link model with everything on: Gilbert-Elliott bursts
// (10 % loss, bursts of 3), 50 ms delay, 20 ms jitter with reordering, a
// 20 Hz rate limit offered at 100 Hz.
void BM_ChannelLinkSample(benchmark::State& state) {
  channel::LinkSpec spec;
  spec.delay_s = 0.05;
  spec.jitter_s = 0.02;
  spec.reorder = true;
  spec.rate_hz = 20.0;
  spec.loss = {0.1, 3.0};
  channel::Link link(spec, 42);
  double t = 0.0;
  for (auto _ : state) {
    t += 0.01;
    benchmark::DoNotOptimize(link.Offer(t));
  }
}
BENCHMARK(BM_ChannelLinkSample);

}  // namespace

BENCHMARK_MAIN();
