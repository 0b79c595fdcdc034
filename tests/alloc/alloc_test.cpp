// SPDX-License-Identifier: Apache-2.0
// The steady-state control step allocates nothing: the drone's path (wire
// sample -> Measurement -> DANNC step) and the plant's (measure, command,
// integrate) on the complete mission, after a warm-up. A replaced global
// operator new counts every heap allocation in this executable (which is why
// it is one of its own).
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "control/onboard_controller.hpp"
#include "dds/adapters.hpp"
#include "dds/sample.hpp"
#include "scenario/onboard_config.hpp"
#include "scenario/scenario.hpp"
#include "sim/world.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

using namespace shoal;

struct Mission {
  explicit Mission(const char* name = "paper-complete")
      : scenario(LoadScenario(std::string(SHOAL_SCENARIOS_DIR "/") + name + ".yaml")),
        world(scenario) {
    for (const VehicleSpec& v : scenario.vehicles)
      drones.push_back(std::make_unique<OnboardController>(MakeOnboardConfig(scenario, v.id)));
    outs.resize(drones.size());
  }
  Scenario scenario;
  World world;
  std::vector<std::unique_ptr<OnboardController>> drones;
  std::vector<OnboardOutput> outs;
};

}  // namespace

TEST_CASE("a counted allocation is counted", "[alloc]") {
  const long before = g_allocations.load();
  auto p = std::make_unique<std::vector<int>>(100);
  CHECK(g_allocations.load() - before >= 2);
}

TEST_CASE("steady state: no heap allocation in the drone's or the plant's control step",
          "[alloc]") {
  // The paper's complete mission; a shape change with 30 drones; the field
  // of obstacles with per-drone repulsion; the 6-DOF model with depth.
  const char* name =
      GENERATE("paper-complete", "grid-30-column", "wedge-10-field", "bluerov2-depth");
  INFO("scenario " << name);
  Mission mission(name);
  World& world = mission.world;
  dds::Sample<shoal_Measurement> wire;
  Measurement m, on_board;
  long drone_allocs = 0, plant_allocs = 0, measure_allocs = 0, command_allocs = 0,
       advance_allocs = 0;
  // 60 s warm-up (formation formed, detour under way, every buffer at its
  // working size), then 60 s counted: through the obstacle detour, the
  // acoustic broadcasts and the camera updates.
  const int warm = 6000, counted = 6000;
  for (int k = 0; k < warm + counted; ++k) {
    for (int i = 0; i < world.size(); ++i) {
      long t0 = g_allocations.load();
      world.Measure(i, m);
      dds::ToIdl(m, mission.scenario.vehicles[i].id, 1, wire.get());
      long t1 = g_allocations.load();
      dds::FromIdl(wire.get(), world.control_period(), on_board);
      mission.drones[i]->Step(on_board, mission.outs[i]);
      long t2 = g_allocations.load();
      if (mission.outs[i].send_acoustic) world.SendAcoustic(i, mission.outs[i].acoustic);
      world.SetCommand(i, mission.outs[i].tau, mission.outs[i].tau_z);
      long t3 = g_allocations.load();
      if (k >= warm) {
        drone_allocs += t2 - t1;
        plant_allocs += (t1 - t0) + (t3 - t2);
        measure_allocs += t1 - t0;
        command_allocs += t3 - t2;
      }
    }
    const long t0 = g_allocations.load();
    world.Advance();
    if (k >= warm) {
      plant_allocs += g_allocations.load() - t0;
      advance_allocs += g_allocations.load() - t0;
    }
  }
  INFO("steps counted: " << counted << " x " << world.size() << " vehicles; plant: measure "
                         << measure_allocs << ", command/acoustic " << command_allocs
                         << ", integrate " << advance_allocs);
  CHECK(drone_allocs == 0);
  CHECK(plant_allocs == 0);
}
