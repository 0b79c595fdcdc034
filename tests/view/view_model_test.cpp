// SPDX-License-Identifier: Apache-2.0
// ViewModel: the JSON messages of the live view and of run.mcap's view channels.

#include "view/view_model.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "control/onboard_controller.hpp"
#include "scenario/scenario.hpp"

using namespace shoal;
using namespace shoal::view;
using Catch::Matchers::WithinAbs;
using nlohmann::json;

namespace {

Scenario Load(const std::string& name) {
  return LoadScenario(std::string(SHOAL_SCENARIOS_DIR) + "/" + name + ".yaml");
}

struct Capture {
  std::vector<ViewMessage> all;
  ViewModel::Sink sink() {
    return [this](const ViewMessage& m) { all.push_back(m); };
  }
  std::vector<json> Of(ViewChannel c) const {
    std::vector<json> out;
    for (const ViewMessage& m : all)
      if (m.channel == c) out.push_back(json::parse(m.json));
    return out;
  }
};

std::vector<VehiclePose> Line(const Scenario& s, double spacing) {
  std::vector<VehiclePose> v;
  for (std::size_t i = 0; i < s.vehicles.size(); ++i)
    v.push_back({s.vehicles[i].id, spacing * static_cast<double>(i), 1.0, 0.0, 0, 0, 0.1, 0.5, 0});
  return v;
}

void Running(ViewModel& vm, const Scenario& s, Capture& c) {
  for (const VehicleSpec& v : s.vehicles)
    vm.OnDroneStatus(v.id, DroneState::kRunning, "", 0, c.sink());
}

}  // namespace

TEST_CASE("view scene: obstacles, passage walls, the reference path and the drones", "[view]") {
  const Scenario s = Load("paper-complete");
  ViewModel vm(s, 7);
  const json scene = json::parse(vm.SceneJson());
  CHECK(scene["run_id"] == "0x7");
  CHECK(scene["scenario"] == s.name);
  CHECK(scene["steps"] == s.Steps());
  CHECK(scene["leader"] == s.LeaderId());
  CHECK(scene["drones"].size() == s.vehicles.size());
  REQUIRE(scene["obstacles"].size() == s.obstacles.size());
  CHECK(scene["walls"].size() == 2 * s.passages.size());
  CHECK(scene["path"].size() == s.reference.waypoints.size());
  if (!s.obstacles.empty()) {
    CHECK_THAT(scene["obstacles"][0]["r"].get<double>(), WithinAbs(s.obstacles[0].radius, 0));
    CHECK(scene["bounds"]["xmax"].get<double>() >= s.obstacles[0].center.x());
  }
  if (!s.passages.empty()) {
    // The two walls are the centre line moved by ±width/2.
    const auto& w = scene["walls"];
    const double gap = std::hypot(w[0]["x0"].get<double>() - w[1]["x0"].get<double>(),
                                  w[0]["y0"].get<double>() - w[1]["y0"].get<double>());
    CHECK_THAT(gap, WithinAbs(s.passages[0].width, 1e-9));
  }
}

TEST_CASE("view frames: every N steps, one entry per drone, slots from the offsets", "[view]") {
  const Scenario s = Load("paper-formation");
  ViewModel vm(s, 1, 10);
  Capture c;
  Running(vm, s, c);
  const auto poses = Line(s, 2.0);
  const int leader = s.LeaderId();
  for (const VehicleSpec& v : s.vehicles)
    vm.OnTelemetry(
        {v.id, 0, 0, 0, v.id == leader ? 0.0 : -1.0 * v.id, v.id == leader ? 0.0 : 0.5 * v.id, 1.0},
        c.sink());
  for (std::uint64_t k = 0; k < 25; ++k)
    vm.OnTruth(k, static_cast<std::int64_t>(k) * 10'000'000, poses, c.sink());
  const auto frames = c.Of(ViewChannel::kFrame);
  REQUIRE(frames.size() == 3);  // steps 0, 10, 20
  const json& f = frames[2];
  CHECK(f["step"] == 20);
  CHECK_THAT(f["t"].get<double>(), WithinAbs(0.2, 1e-12));
  CHECK(f["state"] == "running");
  REQUIRE(f["drones"].size() == s.vehicles.size());
  double lx = 0, ly = 0;
  for (const json& d : f["drones"])
    if (d["id"] == leader) lx = d["x"], ly = d["y"];
  for (const json& d : f["drones"]) {
    if (d["id"] == leader) {
      CHECK(d["mode"] == "leading");
      CHECK(d["leading"] == true);
      CHECK(d["slot"].is_null());
      continue;
    }
    CHECK(d["mode"] == "armed");
    const int id = d["id"];
    // slot = leader + δ_i − δ_leader, δ_leader = 0 here.
    CHECK_THAT(d["slot"]["x"].get<double>(), WithinAbs(lx - 1.0 * id, 1e-12));
    CHECK_THAT(d["slot"]["y"].get<double>(), WithinAbs(ly + 0.5 * id, 1e-12));
  }
  CHECK(c.Of(ViewChannel::kFoxgloveScene).size() == 3);
  const json scene = c.Of(ViewChannel::kFoxgloveScene).back();
  CHECK(scene["entities"].size() == s.vehicles.size() + 1);  // the drones and the world
  const json tf = c.Of(ViewChannel::kFoxgloveTf).back();
  CHECK(tf["transforms"].size() == s.vehicles.size() + 1);
  CHECK(tf["transforms"][0]["child_frame_id"] == "ned");
}

TEST_CASE("view pairs: the pairs nearer than 3 d_in, nearest first", "[view]") {
  const Scenario s = Load("paper-formation");
  const double d_in = s.collision_avoidance.d_in;
  ViewModel vm(s, 1);
  Capture c;
  auto poses = Line(s, 10.0 * d_in);
  poses[1].x = poses[0].x + 0.5 * d_in;  // 0 and 1 too close
  poses[2].x = poses[1].x + 2.0 * d_in;  // 1 and 2 near
  vm.OnTruth(0, 0, poses, c.sink());
  const json f = c.Of(ViewChannel::kFrame).at(0);
  REQUIRE(f["pairs"].size() >= 2);
  CHECK_THAT(f["pairs"][0]["d"].get<double>(), WithinAbs(0.5 * d_in, 1e-12));
  CHECK(f["pairs"][0]["d"].get<double>() <= f["pairs"][1]["d"].get<double>());
  CHECK(f["min_pair"]["a"] == s.vehicles[0].id);
  CHECK(f["min_pair"]["b"] == s.vehicles[1].id);
  for (const json& p : f["pairs"]) CHECK(p["d"].get<double>() < 3 * d_in);
}

TEST_CASE("view modes: a lost drone is shown at once with an event, a successor leads", "[view]") {
  const Scenario s = Load("paper-formation");
  ViewModel vm(s, 1, 10);
  Capture c;
  Running(vm, s, c);
  vm.OnTruth(0, 0, Line(s, 2.0), c.sink());
  vm.OnTruth(3, 30'000'000, Line(s, 2.0), c.sink());
  const std::size_t frames_before = c.Of(ViewChannel::kFrame).size();
  const int leader = s.LeaderId();
  vm.OnDroneGone(leader, c.sink());
  CHECK(vm.ModeOf(leader) == "lost");
  const auto frames = c.Of(ViewChannel::kFrame);
  REQUIRE(frames.size() == frames_before + 1);  // not waiting for step 10
  const auto events = c.Of(ViewChannel::kEvents);
  REQUIRE_FALSE(events.empty());
  CHECK(events.back()["message"] == "drone " + std::to_string(leader) + ": leading -> lost");
  CHECK(events.back()["level"] == 4);
  CHECK(events.back()["timestamp"]["nsec"] == 30'000'000);
  // Another drone takes the lead.
  const int next = s.vehicles[1].id == leader ? s.vehicles[0].id : s.vehicles[1].id;
  vm.OnTelemetry({next, 4, 40'000'000, kModeSuccessor, 0, 0, 1.0}, c.sink());
  CHECK(vm.ModeOf(next) == "leading");
  // A status from the lost drone's new process brings it back.
  vm.OnDroneStatus(leader, DroneState::kDisarmed, "", 50'000'000, c.sink());
  CHECK(vm.ModeOf(leader) == "disarmed");
  vm.OnDroneStatus(next, DroneState::kFailsafe, "no plant", 60'000'000, c.sink());
  CHECK(vm.ModeOf(next) == "failsafe");
  CHECK(vm.ModeOf(9999) == "unknown");
}

TEST_CASE("view run state from the plant, unknown drones and other runs are ignored", "[view]") {
  const Scenario s = Load("paper-formation");
  ViewModel vm(s, 5);
  Capture c;
  vm.OnTruth(0, 0, Line(s, 2.0), c.sink());
  PlantStatusReport p;
  p.run_id = 6;  // another run
  p.state = PlantState::kError;
  vm.OnPlantStatus(p, c.sink());
  CHECK(c.Of(ViewChannel::kEvents).empty());
  p.run_id = 5;
  p.state = PlantState::kDone;
  p.misses = 3;
  vm.OnPlantStatus(p, c.sink());
  const json f = c.Of(ViewChannel::kFrame).back();
  CHECK(f["state"] == "done");
  CHECK(f["misses"] == 3);
  vm.OnTelemetry({12345, 0, 0, 0, 0, 0, 1.0}, c.sink());
  vm.OnDroneGone(12345, c.sink());
  CHECK_THROWS_AS(ViewModel(s, 1, 0), std::invalid_argument);
}

TEST_CASE("view channels: topics and schema names", "[view]") {
  CHECK(Info(ViewChannel::kScene).topic == "/shoal/view/scene");
  CHECK(Info(ViewChannel::kScene).latched);
  CHECK(Info(ViewChannel::kFoxgloveScene).schema_name == "foxglove.SceneUpdate");
  for (const ViewChannelInfo& i : ViewChannels()) {
    CHECK(&Info(i.channel) == &i);
    CHECK_NOTHROW(json::parse(i.schema));
  }
}
