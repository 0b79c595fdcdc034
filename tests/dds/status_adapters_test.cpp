// SPDX-License-Identifier: Apache-2.0
// The control-plane adapters (dds/status_adapters.hpp): domain -> IDL ->
// domain gives back every field; strings are cut at the IDL bound and say
// so; an unterminated string is read no further than its array; an
// enumerator outside its IDL enum is refused.
#include "dds/status_adapters.hpp"

#include <catch2/catch.hpp>
#include <cstring>
#include <limits>
#include <string>

using namespace shoal;
using dds::ConvertStatus;

TEST_CASE("status adapters: a DroneStatus goes there and back", "[status_adapters]") {
  DroneStatusReport s;
  s.drone_id = 7;
  s.run_id = 0x1234567890abcdefULL;
  s.step = 4321;
  s.t_s = 86.42;
  s.state = DroneState::kDisarmed;
  s.detail = "joined the run in progress, disarmed";
  s.incarnation = 0xfeedULL;
  s.ready_to_arm = true;
  shoal_DroneStatus w{};
  REQUIRE(dds::ToIdl(s, w) == ConvertStatus::kOk);
  CHECK(w.state == shoal_DRONE_DISARMED);
  CHECK(w.stamp_ns == 86'420'000'000LL);
  DroneStatusReport back;
  REQUIRE(dds::FromIdl(w, back) == ConvertStatus::kOk);
  CHECK(back.drone_id == 7);
  CHECK(back.run_id == s.run_id);
  CHECK(back.step == 4321);
  CHECK(back.t_s == Approx(86.42).epsilon(1e-15));
  CHECK(back.state == DroneState::kDisarmed);
  CHECK(back.detail == s.detail);
  CHECK(back.incarnation == 0xfeedULL);
  CHECK(back.ready_to_arm);
}

TEST_CASE("status adapters: every drone and plant state keeps its IDL value", "[status_adapters]") {
  CHECK(static_cast<int>(DroneState::kStarting) == shoal_DRONE_STARTING);
  CHECK(static_cast<int>(DroneState::kReady) == shoal_DRONE_READY);
  CHECK(static_cast<int>(DroneState::kRunning) == shoal_DRONE_RUNNING);
  CHECK(static_cast<int>(DroneState::kStale) == shoal_DRONE_STALE);
  CHECK(static_cast<int>(DroneState::kFailsafe) == shoal_DRONE_FAILSAFE);
  CHECK(static_cast<int>(DroneState::kDone) == shoal_DRONE_DONE);
  CHECK(static_cast<int>(DroneState::kDisarmed) == shoal_DRONE_DISARMED);
  CHECK(static_cast<int>(PlantState::kReady) == shoal_PLANT_READY);
  CHECK(static_cast<int>(PlantState::kRunning) == shoal_PLANT_RUNNING);
  CHECK(static_cast<int>(PlantState::kDone) == shoal_PLANT_DONE);
  CHECK(static_cast<int>(PlantState::kError) == shoal_PLANT_ERROR);
  CHECK(static_cast<int>(PlantState::kIdle) == shoal_PLANT_IDLE);
  CHECK(static_cast<int>(PlantState::kConfiguring) == shoal_PLANT_CONFIGURING);
  CHECK(static_cast<int>(PlantState::kInterrupted) == shoal_PLANT_INTERRUPTED);
  CHECK(static_cast<int>(RunCommand::kConfigure) == shoal_RUN_CONFIGURE);
  CHECK(static_cast<int>(RunCommand::kStart) == shoal_RUN_START);
  CHECK(static_cast<int>(RunCommand::kStop) == shoal_RUN_STOP);
  CHECK(static_cast<int>(ClockMode::kLockstep) == shoal_CLOCK_LOCKSTEP);
  CHECK(static_cast<int>(ClockMode::kRealtime) == shoal_CLOCK_REALTIME);
}

TEST_CASE("status adapters: a state outside the enum is refused", "[status_adapters]") {
  shoal_DroneStatus w{};
  w.drone_id = 2;
  w.state = static_cast<shoal_DroneState>(99);
  DroneStatusReport back;
  CHECK(dds::FromIdl(w, back) == ConvertStatus::kOutOfRange);
  CHECK(back.state == DroneState::kStarting);
  w.state = static_cast<shoal_DroneState>(-1);
  CHECK(dds::FromIdl(w, back) == ConvertStatus::kOutOfRange);

  shoal_PlantStatus p{};
  p.state = static_cast<shoal_PlantState>(7);
  PlantStatusReport pb;
  CHECK(dds::FromIdl(p, pb) == ConvertStatus::kOutOfRange);

  shoal_RunControl rc{};
  rc.command = static_cast<shoal_RunCommand>(3);
  RunOrder o;
  CHECK(dds::FromIdl(rc, o) == ConvertStatus::kOutOfRange);
  rc.command = shoal_RUN_START;
  rc.clock = static_cast<shoal_ClockMode>(2);
  CHECK(dds::FromIdl(rc, o) == ConvertStatus::kOutOfRange);
}

TEST_CASE("status adapters: a PlantStatus goes there and back", "[status_adapters]") {
  PlantStatusReport s;
  s.run_id = 42;
  s.step = 1000;
  s.t_s = 10.0;
  s.state = PlantState::kRunning;
  s.misses = 3;
  s.detail = "running, lost: 2";
  s.lost_drones = 1;
  s.drones_ever_lost = 2;
  s.latency_samples = 12345;
  s.latency_p50_us = 81.5;
  s.latency_p99_us = 410.25;
  s.latency_max_us = 2200.0;
  s.late_commands = 4;
  s.start_lateness_p99_us = 95.0;
  s.start_lateness_max_us = 1200.5;
  s.rejected_samples = 17;
  s.clock = ClockMode::kRealtime;
  s.rate_factor = 5.0;
  shoal_PlantStatus w{};
  REQUIRE(dds::ToIdl(s, w) == ConvertStatus::kOk);
  PlantStatusReport b;
  REQUIRE(dds::FromIdl(w, b) == ConvertStatus::kOk);
  CHECK(b.run_id == 42);
  CHECK(b.step == 1000);
  CHECK(b.t_s == 10.0);
  CHECK(b.state == PlantState::kRunning);
  CHECK(b.misses == 3);
  CHECK(b.detail == s.detail);
  CHECK(b.lost_drones == 1);
  CHECK(b.drones_ever_lost == 2);
  CHECK(b.latency_samples == 12345);
  CHECK(b.latency_p50_us == 81.5);
  CHECK(b.latency_p99_us == 410.25);
  CHECK(b.latency_max_us == 2200.0);
  CHECK(b.late_commands == 4);
  CHECK(b.start_lateness_p99_us == 95.0);
  CHECK(b.start_lateness_max_us == 1200.5);
  CHECK(b.rejected_samples == 17);
  CHECK(b.clock == ClockMode::kRealtime);
  CHECK(b.rate_factor == 5.0);
}

TEST_CASE("status adapters: RunControl, ArmCommand and RecorderStatus go there and back",
          "[status_adapters]") {
  RunOrder o;
  o.run_id = 9;
  o.command = RunCommand::kStop;
  o.step = 22000;
  o.scenario_path = "/srv/runs/paper-formation.yaml";
  o.clock = ClockMode::kRealtime;
  o.rate_factor = 2.5;
  shoal_RunControl rc{};
  REQUIRE(dds::ToIdl(o, rc) == ConvertStatus::kOk);
  RunOrder ob;
  REQUIRE(dds::FromIdl(rc, ob) == ConvertStatus::kOk);
  CHECK(ob.run_id == 9);
  CHECK(ob.command == RunCommand::kStop);
  CHECK(ob.step == 22000);
  CHECK(ob.scenario_path == o.scenario_path);
  CHECK(ob.clock == ClockMode::kRealtime);
  CHECK(ob.rate_factor == 2.5);

  const ArmOrder a{3, 9, 77, 12.25, true, "fresh data after rejoining"};
  shoal_ArmCommand aw{};
  REQUIRE(dds::ToIdl(a, aw) == ConvertStatus::kOk);
  ArmOrder ab;
  REQUIRE(dds::FromIdl(aw, ab) == ConvertStatus::kOk);
  CHECK(ab.drone_id == 3);
  CHECK(ab.run_id == 9);
  CHECK(ab.incarnation == 77);
  CHECK(ab.t_s == 12.25);
  CHECK(ab.armed);
  CHECK(ab.reason == a.reason);

  shoal_RecorderStatus rw{};
  REQUIRE(dds::ToIdl(RecorderProgress{9, 640}, rw) == ConvertStatus::kOk);
  RecorderProgress rb;
  dds::FromIdl(rw, rb);
  CHECK(rb.run_id == 9);
  CHECK(rb.recorded_steps == 640);
}

TEST_CASE("status adapters: a string over the IDL bound is cut there and says so",
          "[status_adapters]") {
  RunOrder o;
  o.run_id = 1;
  o.scenario_path = "/" + std::string(300, 'a');
  shoal_RunControl rc{};
  CHECK(dds::ToIdl(o, rc) == ConvertStatus::kTooManyElements);
  CHECK(std::strlen(rc.scenario_path) == 256);
  o.scenario_path = "/" + std::string(255, 'a');  // exactly the bound
  CHECK(dds::ToIdl(o, rc) == ConvertStatus::kOk);

  DroneStatusReport s;
  s.detail = std::string(65, 'x');
  shoal_DroneStatus w{};
  CHECK(dds::ToIdl(s, w) == ConvertStatus::kTooManyElements);
  CHECK(std::strlen(w.detail) == 64);

  // A bad time and a cut string: the first problem found is reported, and
  // both fields are still written.
  s.t_s = std::numeric_limits<double>::infinity();
  CHECK(dds::ToIdl(s, w) == ConvertStatus::kBadTime);
  CHECK(w.stamp_ns == 0);
  CHECK(std::strlen(w.detail) == 64);
}

TEST_CASE("status adapters: an unterminated string is read no further than its array",
          "[status_adapters]") {
  shoal_DroneStatus w{};
  std::memset(w.detail, 'z', sizeof(w.detail));  // no NUL anywhere (a foreign writer)
  DroneStatusReport b;
  REQUIRE(dds::FromIdl(w, b) == ConvertStatus::kOk);
  CHECK(b.detail == std::string(sizeof(w.detail), 'z'));
}
