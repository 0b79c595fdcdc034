// SPDX-License-Identifier: Apache-2.0
// The supervisor's fleet policy (sim/fleet_monitor.hpp), branch by branch, on
// the paper's three-drone formation: 1 leads, 2 and 3 sense 1 and each other.
#include "sim/fleet_monitor.hpp"

#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

using namespace shoal;

namespace {

constexpr std::uint64_t kRun = 0xabc;

Scenario Formation() { return LoadScenario(SHOAL_SCENARIOS_DIR "/paper-formation.yaml"); }

DroneStatusReport Status(int id, DroneState state, std::uint64_t incarnation,
                         std::uint64_t run = kRun, std::string detail = "") {
  DroneStatusReport s;
  s.drone_id = id;
  s.run_id = run;
  s.state = state;
  s.incarnation = incarnation;
  s.detail = std::move(detail);
  return s;
}

struct Fixture {
  Scenario scenario = Formation();
  std::vector<std::string> events;
  FleetMonitor fleet{scenario, kRun, [this](const std::string& e) { events.push_back(e); }};

  bool Said(const std::string& text) const {
    for (const std::string& e : events)
      if (e.find(text) != std::string::npos) return true;
    return false;
  }
  /// Every drone RUNNING in the run, one process each (incarnation 10 + id).
  void AllRunning() {
    for (int id : {1, 2, 3}) fleet.OnStatus(Status(id, DroneState::kRunning, 10 + id), 0.0);
    fleet.Started();
  }
};

}  // namespace

TEST_CASE("fleet: states are tracked per drone and a status of another run marks it busy",
          "[fleet]") {
  Fixture f;
  CHECK_FALSE(f.fleet.StateOf(1).has_value());
  f.fleet.OnStatus(Status(1, DroneState::kReady, 11), 0.0);
  f.fleet.OnStatus(Status(2, DroneState::kRunning, 12, /*run=*/0x999), 0.0);
  CHECK(f.fleet.StateOf(1) == DroneState::kReady);
  CHECK_FALSE(f.fleet.StateOf(2).has_value());  // not in this run
  CHECK(f.fleet.Busy(2));
  CHECK_FALSE(f.fleet.AllIn(DroneState::kReady));
  f.fleet.OnStatus(Status(2, DroneState::kReady, 12), 0.0);
  f.fleet.OnStatus(Status(3, DroneState::kReady, 13), 0.0);
  CHECK(f.fleet.AllIn(DroneState::kReady));
  CHECK(f.fleet.FirstIn(DroneState::kFailsafe) == 0);
  CHECK(f.Said("drone 1: READY"));
  // A STARTING status before CONFIGURE (run id 0) is this fleet's drone, not busy.
  Fixture g;
  g.fleet.OnStatus(Status(3, DroneState::kStarting, 13, 0), 0.0);
  CHECK_FALSE(g.fleet.Busy(3));
  CHECK(g.fleet.StateOf(3) == DroneState::kStarting);
}

TEST_CASE("fleet: a state or detail change is an event, a repeat is not", "[fleet]") {
  Fixture f;
  f.fleet.OnStatus(Status(2, DroneState::kRunning, 12, kRun, "running"), 0.0);
  f.fleet.OnStatus(Status(2, DroneState::kRunning, 12, kRun, "running"), 0.0);
  CHECK(f.events.size() == 1);
  f.fleet.OnStatus(Status(2, DroneState::kRunning, 12, kRun, "joined the run in progress"), 0.0);
  CHECK(f.events.size() == 2);
}

TEST_CASE("fleet: the first FAILSAFE of a drone is counted once", "[fleet]") {
  Fixture f;
  CHECK(f.fleet.OnStatus(Status(3, DroneState::kFailsafe, 13), 0.0).new_failsafe);
  CHECK_FALSE(
      f.fleet.OnStatus(Status(3, DroneState::kFailsafe, 13, kRun, "again"), 0.0).new_failsafe);
  CHECK(f.fleet.FirstIn(DroneState::kFailsafe) == 3);
}

TEST_CASE("fleet: a lost follower is degraded, the graph still reaches the others", "[fleet]") {
  Fixture f;
  f.AllRunning();
  f.fleet.OnGone(3);
  CHECK(f.fleet.IsLost(3));
  CHECK(f.fleet.lost() == std::vector<int>{3});
  CHECK(f.fleet.degraded());
  CHECK(f.Said("drone 3 lost liveliness"));
  CHECK(f.Said("the sensing graph still reaches every live drone (lost: 3)"));
  f.fleet.Lose(3);  // idempotent
  CHECK(f.fleet.lost().size() == 1);
}

TEST_CASE("fleet: the leader's loss names its successor, or says none is left", "[fleet]") {
  Fixture f;
  f.AllRunning();
  f.fleet.OnGone(1);
  CHECK(f.Said("the leader (drone 1) is lost and no successor is left"));
  CHECK(f.Said("drone(s) 2, 3 can no longer reach the reference"));

  Fixture g;
  g.scenario.faults.leader_successors = {2};
  g.AllRunning();
  g.fleet.OnGone(1);
  CHECK(g.Said("the leader (drone 1) is lost: drone 2 is its successor"));
}

TEST_CASE("fleet: a drone that finished, or is busy elsewhere, is not lost when it goes",
          "[fleet]") {
  Fixture f;
  f.AllRunning();
  f.fleet.Stopping();
  f.fleet.OnStatus(Status(2, DroneState::kDone, 12), 0.0);
  f.fleet.OnGone(2);
  CHECK_FALSE(f.fleet.IsLost(2));
  CHECK_FALSE(f.fleet.degraded());

  Fixture g;
  g.fleet.OnStatus(Status(2, DroneState::kRunning, 12, 0x999), 0.0);
  g.fleet.OnGone(2);
  CHECK_FALSE(g.fleet.IsLost(2));
}

TEST_CASE("fleet: DONE before the STOP is a drone that left the run", "[fleet]") {
  Fixture f;
  f.AllRunning();
  f.fleet.OnStatus(Status(3, DroneState::kDone, 13, kRun, "interrupted"), 0.0);
  CHECK(f.fleet.IsLost(3));
  CHECK(f.Said("drone 3 left the run before its end (interrupted)"));
  // Before START, DONE loses nobody.
  Fixture g;
  g.fleet.OnStatus(Status(3, DroneState::kDone, 13), 0.0);
  CHECK_FALSE(g.fleet.IsLost(3));
}

TEST_CASE("fleet: a stalled process that speaks again is back (a return)", "[fleet]") {
  Fixture f;
  f.AllRunning();
  f.fleet.OnGone(2);
  REQUIRE(f.fleet.IsLost(2));
  f.fleet.OnStatus(Status(2, DroneState::kRunning, 12), 1.0);
  CHECK_FALSE(f.fleet.IsLost(2));
  CHECK(f.fleet.returns() == 1);
  CHECK(f.fleet.rejoins() == 0);
  CHECK(f.fleet.degraded());  // it was lost for a while
  CHECK(f.Said("drone 2 is back (the same process, after a stall)"));
}

TEST_CASE("fleet: a new process is a rejoin, armed once when it is ready", "[fleet]") {
  Fixture f;
  f.AllRunning();
  // A restart whose loss of liveliness was not seen: the new incarnation tells.
  DroneStatusReport s = Status(3, DroneState::kDisarmed, 99, kRun, "joined, disarmed");
  FleetMonitor::Outcome o = f.fleet.OnStatus(s, 12.5);
  CHECK(f.fleet.rejoins() == 1);
  CHECK_FALSE(f.fleet.IsLost(3));
  CHECK(f.Said("drone 3: a new process (restarted)"));
  CHECK_FALSE(o.arm.has_value());  // not ready yet
  s.ready_to_arm = true;
  o = f.fleet.OnStatus(s, 13.0);
  REQUIRE(o.arm.has_value());
  CHECK(o.arm->drone_id == 3);
  CHECK(o.arm->run_id == kRun);
  CHECK(o.arm->incarnation == 99);
  CHECK(o.arm->armed);
  CHECK(o.arm->t_s == 13.0);
  // One order per process.
  CHECK_FALSE(f.fleet.OnStatus(s, 13.1).arm.has_value());
  // Not for another run, nor when the scenario says not to re-arm.
  Fixture g;
  g.scenario.faults.rearm = false;
  DroneStatusReport r = Status(3, DroneState::kDisarmed, 7);
  r.ready_to_arm = true;
  CHECK_FALSE(g.fleet.OnStatus(r, 0.0).arm.has_value());
}

TEST_CASE(
    "fleet: the rows tell who leads, a hand-over degrades the run, the hand-back does not "
    "count twice",
    "[fleet]") {
  Fixture f;
  f.AllRunning();
  CHECK(f.fleet.leading() == 1);
  f.fleet.OnRow(1, 2, /*successor_leads=*/true);
  CHECK(f.fleet.leading() == 2);
  CHECK(f.fleet.handovers() == 1);
  CHECK(f.fleet.degraded());
  f.fleet.OnRow(1, 2, true);  // still leading: no new hand-over
  CHECK(f.fleet.handovers() == 1);
  f.fleet.OnRow(1, 2, false);  // the successor bit is gone: the leader is back
  CHECK(f.fleet.leading() == 1);
  CHECK(f.fleet.handovers() == 2);
  CHECK(f.Said("hand-over: drone 1 leads again in place of drone 2"));
  // The scenario's leader's own rows never carry the bit and change nothing.
  f.fleet.OnRow(0, 1, false);
  CHECK(f.fleet.handovers() == 2);
}
