// SPDX-License-Identifier: Apache-2.0
// RowFeed: the view of an in-process run, fed from the harness's rows.

#include "view/row_feed.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

using namespace shoal;
using namespace shoal::view;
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
  std::vector<std::string> Events() const {
    std::vector<std::string> out;
    for (const json& e : Of(ViewChannel::kEvents)) out.push_back(e["message"]);
    return out;
  }
};

// Drone i of step k at x = k + i / 10, y = -i, heading 0.1 i, 20 ms a step.
TelemetryRow Row(std::uint64_t k, int id, int i) {
  TelemetryRow r;
  r.step = k;
  r.t_s = 0.02 * static_cast<double>(k);
  r.id = id;
  r.truth.eta = {static_cast<double>(k) + 0.1 * i, -static_cast<double>(i), 0.1 * i};
  r.truth.nu = {0.3, 0.4, 0.0};
  r.truth.z = 1.5;
  r.out.delta = {2.0 * i, 0.0};
  return r;
}

}  // namespace

TEST_CASE("row feed: a frame every 10 steps, drones where the rows put them", "[view]") {
  const Scenario s = Load("paper-complete");
  REQUIRE(s.vehicles.size() == 3);
  ViewModel vm(s, 0);
  Capture c;
  RowFeed feed(vm, 0, s.vehicles.size(), c.sink());
  feed.Start();
  for (std::uint64_t k = 0; k <= 20; ++k)
    for (int i = 0; i < 3; ++i) feed.OnRow(Row(k, s.vehicles[i].id, i));
  feed.Finish();

  // The first frame of each step (modes changing at the end add more).
  std::vector<json> due;
  for (const json& f : c.Of(ViewChannel::kFrame))
    if (due.empty() || due.back()["step"] != f["step"]) due.push_back(f);
  REQUIRE(due.size() == 3);
  CHECK(due[0]["step"] == 0);
  CHECK(due[1]["step"] == 10);
  const json& last = due.back();
  CHECK(last["step"] == 20);
  CHECK(last["t"] == 0.02 * 20);
  REQUIRE(last["drones"].size() == 3);
  for (int i = 0; i < 3; ++i) {
    const json& d = last["drones"][i];
    CHECK(d["id"] == s.vehicles[i].id);
    CHECK(d["x"] == 20.0 + 0.1 * i);
    CHECK(d["y"] == -i);
    CHECK(d["z"] == 1.5);
    CHECK(d["psi"] == 0.1 * i);
    CHECK(d["u"] == 0.5);  // the speed: hypot(0.3, 0.4)
    CHECK(d["mode"] == (s.vehicles[i].id == s.LeaderId() ? "leading" : "armed"));
  }
  // The log_time of a frame is its step's time.
  for (const ViewMessage& m : c.all)
    if (m.channel == ViewChannel::kFrame && json::parse(m.json)["step"] == 20)
      CHECK(m.log_time_ns == 400'000'000);
  const std::vector<std::string> events = c.Events();
  REQUIRE(events.size() >= 3);
  CHECK(events.front() == "run start");
  CHECK(events.back() == "run stop");
  CHECK(std::find(events.begin(), events.end(), "plant: done") != events.end());
  CHECK(c.Of(ViewChannel::kFrame).back()["state"] == "done");
}

TEST_CASE("row feed: a step short of a drone is passed on when the next one begins", "[view]") {
  const Scenario s = Load("paper-complete");
  ViewModel vm(s, 0);
  Capture c;
  RowFeed feed(vm, 0, s.vehicles.size(), c.sink());
  feed.Start();
  // Step 0 complete; step 10 with two of the three drones, then step 11.
  for (int i = 0; i < 3; ++i) feed.OnRow(Row(0, s.vehicles[i].id, i));
  for (int i = 0; i < 2; ++i) feed.OnRow(Row(10, s.vehicles[i].id, i));
  const std::size_t before = c.Of(ViewChannel::kFrame).size();
  feed.OnRow(Row(11, s.vehicles[0].id, 0));
  const std::vector<json> frames = c.Of(ViewChannel::kFrame);
  REQUIRE(frames.size() == before + 1);
  const json& f = frames.back();
  CHECK(f["step"] == 10);
  // The third drone is still where step 0 left it.
  CHECK(f["drones"][0]["x"] == 10.0);
  CHECK(f["drones"][1]["x"] == 10.1);
  CHECK(f["drones"][2]["x"] == 0.2);
}

TEST_CASE("row feed: the view's pose of a vehicle state", "[view]") {
  VehicleState st;
  st.eta = {1.0, 2.0, 0.5};
  st.nu = {0.7, -0.1, 0.2};
  st.z = 3.0;
  st.phi = 0.01;
  st.theta = -0.02;
  const VehiclePose p = PoseOf(4, st);
  CHECK(p.id == 4);
  CHECK(p.x == 1.0);
  CHECK(p.y == 2.0);
  CHECK(p.z == 3.0);
  CHECK(p.phi == 0.01);
  CHECK(p.theta == -0.02);
  CHECK(p.psi == 0.5);
  CHECK(p.u == 0.7);
  CHECK(p.v == -0.1);
}
