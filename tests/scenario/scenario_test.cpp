// SPDX-License-Identifier: Apache-2.0
// Tests of the scenario loader (common/scenario): every file the project ships
// loads, a fixture with every section is read field by field, and each class
// of bad input is rejected with "<origin>:<line>: <field path>: <what>".

#include "scenario/scenario.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "control/onboard_controller.hpp"
#include "scenario/onboard_config.hpp"

namespace shoal {
namespace {

namespace fs = std::filesystem;
using Catch::Matchers::Contains;

const std::string kOrigin = "inline.yaml";

// A valid scenario without a reference path (5 lines) ...
const std::string kHead =
    "name: t\n"                                     // 1
    "vehicles:\n"                                   // 2
    "  - {id: 1, leader: true}\n"                   // 3
    "  - {id: 2, offset: [0, 5]}\n"                 // 4
    "graph: {reference: [1], senses: {2: [1]}}\n";  // 5
// ... and with one (6 lines): text appended to kBase starts on line 7.
const std::string kBase = kHead + "reference: {waypoints: [[0, 0], [10, 0]]}\n";

std::string FixturePath(const std::string& name) {
  return std::string(SHOAL_SCENARIO_FIXTURES) + "/" + name;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The ScenarioError message for a text that must not load ("" if it loads).
std::string ErrorOf(const std::string& yaml, const std::string& origin = kOrigin) {
  try {
    ParseScenario(yaml, origin);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

struct BadCase {
  std::string yaml;
  int line;
  std::string path;      // field path the message must name
  std::string fragment;  // the complaint, with the offending value
};

/// Each case must fail with "inline.yaml:<line>: <path>: ...<fragment>...".
void CheckRejected(const std::vector<BadCase>& cases) {
  for (const BadCase& c : cases) {
    INFO("YAML:\n" << c.yaml);
    const std::string msg = ErrorOf(c.yaml);
    REQUIRE_FALSE(msg.empty());
    CHECK_THAT(msg, Contains(kOrigin + ":" + std::to_string(c.line) + ": " + c.path + ": "));
    CHECK_THAT(msg, Contains(c.fragment));
  }
}

}  // namespace

TEST_CASE("every scenario in deploy/scenarios loads", "[scenario]") {
  std::vector<fs::path> files;
  const fs::path dir = SHOAL_SCENARIOS_DIR;
  if (fs::is_directory(dir)) {
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
      if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path());
    }
  }
  if (files.empty()) {
    WARN("no .yaml files in " << dir.string() << "; nothing to check");
    return;
  }
  for (const fs::path& f : files) {
    INFO("file: " << f.string());
    Scenario s;
    REQUIRE_NOTHROW(s = LoadScenario(f.string()));
    CHECK_FALSE(s.name.empty());
    CHECK(s.source == f.string());
    CHECK(s.SensesReference(s.LeaderId()));
    CHECK(s.Steps() > 0);
    CHECK(s.reference.waypoints.size() >= 2);
  }
}

TEST_CASE("a file with every section is read field by field", "[scenario]") {
  const std::string path = FixturePath("complete.yaml");
  const Scenario s = LoadScenario(path);

  CHECK(s.name == "fixture-complete");
  CHECK(s.source == path);
  CHECK(s.seed == 42);
  CHECK(s.duration_s == 120.5);
  CHECK(s.clock == ClockMode::kRealtime);
  CHECK(s.rates.control_hz == 50.0);
  CHECK(s.rates.camera_hz == 10.0);
  CHECK(s.rates.integration_step_s == 0.002);
  CHECK(s.rates.acoustic_hz == 1.0);
  CHECK(s.model == "bluerov1-3dof");

  CHECK(s.vehicle.mass_diag == Vector3d(13, 21, 0.2));
  CHECK(s.vehicle.damping_diag == Vector3d(30, 140, 0.1));
  CHECK(s.vehicle.tau_max == Vector3d(35, 18, 3.5));
  // disturbance: {paper_eq33: false, current: [0.05, -0.02]}
  CHECK_FALSE(s.disturbance.paper_eq33);
  CHECK_FALSE(s.vehicle.unmodelled_dynamics);
  CHECK_FALSE(s.vehicle.disturbance);
  CHECK(s.disturbance.current == Vector2d(0.05, -0.02));
  CHECK(s.vehicle.current_ned == Vector2d(0.05, -0.02));

  REQUIRE(s.vehicles.size() == 4);
  CHECK(s.vehicles[0].id == 1);
  CHECK(s.vehicles[0].leader);
  CHECK(s.vehicles[0].initial == Vector3d(6, 0, 1.5708));
  CHECK(s.vehicles[0].initial_nu == Vector3d(0.1, 0, 0));
  CHECK(s.vehicles[0].offset == Vector2d(8.660254, 0));
  CHECK_FALSE(s.vehicles[1].leader);
  CHECK(s.vehicles[1].initial_nu == Vector3d::Zero());
  CHECK(s.vehicles[2].id == 3);  // block-style mapping
  CHECK(s.vehicles[2].initial_nu == Vector3d(0, 0.05, -0.01));
  CHECK(s.vehicles[2].offset == Vector2d(0, -5));
  CHECK(s.vehicles[3].id == 7);
  CHECK_FALSE(s.vehicles[3].leader);

  CHECK(s.graph.reference == std::vector<int>{1});
  REQUIRE(s.graph.senses.size() == 3);
  CHECK(s.graph.senses.at(2) == std::vector<int>{1, 3});
  CHECK(s.graph.senses.at(3) == std::vector<int>{1, 2});
  CHECK(s.graph.senses.at(7) == std::vector<int>{3});

  REQUIRE(s.reference.waypoints.size() == 4);
  CHECK(s.reference.waypoints[0] == Vector2d(0, 6));
  CHECK(s.reference.waypoints[3] == Vector2d(30, 6));
  CHECK(s.reference.speed_mps == 0.25);
  CHECK(s.reference.corner_radius_m == 1.5);

  const ControllerParams& c = s.controller;
  CHECK(c.q_diag == (Vector6d() << 2, 2, 1, 1, 1, 0.5).finished());
  CHECK(c.basis.neurons == 12);
  CHECK(c.basis.kind == BasisKind::kLogSigmoid);
  CHECK(c.basis.width == 0.7);
  CHECK(c.basis.kappa == 3.0);
  CHECK(c.basis.input_scale == (Vector6d() << 4, 4, 1.5, 0.6, 0.6, 0.4).finished());
  CHECK(c.gamma_c == 0.003);
  CHECK(c.c0 == 1.2);
  CHECK(c.c_min == 1.1);
  CHECK(c.c_max == 2.5);
  CHECK(c.gamma_w == 0.4);
  CHECK(c.w_bound == Vector3d(12, 30, 0.5));
  CHECK(c.w_epsilon == 0.2);
  CHECK(c.gamma_s == 0.02);
  CHECK(c.s_max == 0.6);
  CHECK(c.robust_floor == 0.1);

  CHECK_FALSE(s.collision_avoidance.enabled);
  CHECK(s.collision_avoidance.d_in == 3.5);
  CHECK(s.collision_avoidance.d_out == 6.5);
  CHECK(s.collision_avoidance.sigma == 2.5);
  CHECK(s.collision_avoidance.gain == 50.0);

  REQUIRE(s.obstacles.size() == 2);
  CHECK(s.obstacles[1].center == Vector2d(22, 13));
  CHECK(s.obstacles[1].radius == 0.5);
  CHECK(s.obstacle_avoidance.enabled);
  CHECK(s.obstacle_avoidance.r_in == 11.0);
  CHECK(s.obstacle_avoidance.clearance == 3.0);
  CHECK(s.obstacle_avoidance.ramp_length == 5.5);

  REQUIRE(s.passages.size() == 1);
  CHECK(s.passages[0].start == Vector2d(10, 12));
  CHECK(s.passages[0].end == Vector2d(20, 12));
  CHECK(s.passages[0].width == 8.0);
  CHECK(s.passages[0].delta == 2.0);

  CHECK(s.formation.scale_rate == 0.04);
  CHECK(s.formation.passage_lookahead == 9.0);
  CHECK(s.formation.passage_exit_margin == 2.5);

  CHECK(s.sensors.camera.range_m == 35.0);
  CHECK(s.sensors.camera.fov_deg == 270.0);
  CHECK(s.sensors.camera.noise_pos_m == 0.05);
  CHECK(s.sensors.camera.noise_psi_rad == 0.01);
  CHECK(s.sensors.camera.noise_vel_mps == 0.02);
  CHECK(s.sensors.sonar_range_m == 25.0);
  CHECK(s.sensors.passage_range_m == 28.0);
}

TEST_CASE("Scenario accessors", "[scenario]") {
  const Scenario s = LoadScenario(FixturePath("complete.yaml"));

  CHECK(s.LeaderId() == 1);
  CHECK(s.Vehicle(3).offset == Vector2d(0, -5));
  CHECK(&s.Vehicle(7) == &s.vehicles[3]);
  CHECK_THROWS_AS(s.Vehicle(99), std::out_of_range);
  CHECK_THROWS_WITH(s.Vehicle(99), Contains("99"));

  CHECK(s.Senses(2) == std::vector<int>{1, 3});
  CHECK(s.Senses(1).empty());  // the leader senses nobody
  CHECK(s.SensesReference(1));
  CHECK_FALSE(s.SensesReference(2));

  CHECK(s.ControlPeriod() == Approx(0.02));
  CHECK(s.Steps() == 6025);  // llround(120.5 s · 50 Hz)
}

TEST_CASE("a minimal file keeps the struct defaults", "[scenario]") {
  const Scenario s = ParseScenario(kBase, kOrigin);
  const Scenario d;
  CHECK(s.source == kOrigin);
  CHECK(s.seed == d.seed);
  CHECK(s.duration_s == d.duration_s);
  CHECK(s.clock == ClockMode::kLockstep);
  CHECK(s.rates.control_hz == d.rates.control_hz);
  CHECK(s.rates.integration_step_s == d.rates.integration_step_s);
  CHECK(s.vehicle.mass_diag == d.vehicle.mass_diag);
  CHECK(s.vehicle.unmodelled_dynamics);  // paper_eq33 defaults to true
  CHECK(s.vehicle.disturbance);
  CHECK(s.controller.gamma_c == d.controller.gamma_c);
  CHECK(s.controller.basis.neurons == d.controller.basis.neurons);
  CHECK(s.controller.basis.kind == BasisKind::kGaussian);
  CHECK(s.collision_avoidance.d_out == d.collision_avoidance.d_out);
  CHECK(s.obstacles.empty());
  CHECK(s.passages.empty());
  CHECK(s.sensors.camera.fov_deg == d.sensors.camera.fov_deg);
  CHECK(s.Steps() == 22000);  // 220 s at 100 Hz
}

TEST_CASE("accepted edge values", "[scenario]") {
  // A step that divides the control period only to within rounding.
  CHECK_NOTHROW(ParseScenario(
      kBase + "rates: {control_hz: 30, camera_hz: 30, integration_step_s: 0.000333333333333}\n",
      kOrigin));
  // A relay chain 3 -> 2 -> 1 reaches the reference; fov 360 is allowed.
  CHECK_NOTHROW(
      ParseScenario("name: chain\n"
                    "vehicles: [{id: 1, leader: true}, {id: 2}, {id: 3}]\n"
                    "graph: {reference: [1], senses: {3: [2], 2: [1], 1: [2]}}\n"
                    "reference: {waypoints: [[0, 0], [5, 5]], corner_radius_m: 0}\n"
                    "sensors: {camera: {fov_deg: 360}}\n"
                    "channel: {}\n",
                    kOrigin));
}

TEST_CASE("controller.w_bound takes one number for all three axes", "[scenario]") {
  const Scenario s = ParseScenario(kBase + "controller: {w_bound: 4}\n", kOrigin);
  CHECK(s.controller.w_bound == Vector3d(4, 4, 4));
  CheckRejected({
      {kBase + "controller: {w_bound: [1, 2]}\n", 7, "controller.w_bound",
       "expected a list of 3 numbers, got 2 numbers"},
      {kBase + "controller: {w_bound: [1, 0, 2]}\n", 7, "controller.w_bound[1]",
       "must be > 0, got 0"},
      {kBase + "controller: {w_bound: -1}\n", 7, "controller.w_bound[0]", "must be > 0, got -1"},
  });
}

TEST_CASE("a missing or unreadable file is reported with its path", "[scenario]") {
  const std::string missing = FixturePath("does-not-exist.yaml");
  CHECK_THROWS_AS(LoadScenario(missing), ScenarioError);
  CHECK_THROWS_WITH(LoadScenario(missing), Contains(missing) && Contains("cannot open"));

  const std::string dir = SHOAL_SCENARIO_FIXTURES;
  CHECK_THROWS_WITH(LoadScenario(dir), Contains(dir) && Contains("directory"));
}

TEST_CASE("YAML syntax errors name the file and line", "[scenario]") {
  const std::string path = FixturePath("bad_syntax.yaml");
  CHECK_THROWS_WITH(LoadScenario(path),
                    Contains(path + ":5: YAML syntax error") && Contains("end of map not found"));

  CHECK_THAT(ErrorOf("name: t\nvehicles:\n  - {id: 1, leader: true}\n bad: indent\n"),
             Contains("inline.yaml:4: YAML syntax error"));
  CHECK_THAT(ErrorOf("name: [t]]\n"), Contains("inline.yaml:1: YAML syntax error"));
  CHECK_THAT(ErrorOf(""), Contains("inline.yaml:1: the document is empty"));
  CHECK_THAT(ErrorOf("# just a comment\n"), Contains("inline.yaml:1: the document is empty"));
  CHECK_THAT(ErrorOf("- a\n- b\n"), Contains("inline.yaml:1: expected a mapping, got a list"));
  CHECK_THAT(ErrorOf(kBase + "---\nname: second\n"),
             Contains("inline.yaml:8: more than one YAML document"));
}

TEST_CASE("streams that make yaml-cpp's LoadAll loop forever are syntax errors", "[scenario]") {
  // Found by the fuzzer (tests/fuzz): yaml-cpp 0.7's LoadAll never returns
  // on these (a null document per call, no input consumed, memory growing).
  for (const char* text : {",#", ",", "\n,\n", ",n#> 2t,0,nP"}) {
    CAPTURE(text);
    CHECK_THAT(ErrorOf(text), Contains("inline.yaml:") && Contains("YAML syntax error"));
  }
}

TEST_CASE("a truncated file is rejected", "[scenario]") {
  const std::string path = FixturePath("complete.yaml");
  const std::string text = ReadText(path);
  const auto line_at = [&](std::size_t pos) {
    return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
  };

  SECTION("cut inside a flow list") {
    const std::size_t cut = text.find("[0, 12]") + 4;  // "... [[0, 6], [0, 1"
    REQUIRE(cut > 4);
    CHECK_THAT(ErrorOf(text.substr(0, cut), path),
               Contains(path + ":" + std::to_string(line_at(cut)) + ": YAML syntax error") &&
                   Contains("end of sequence flow not found"));
  }
  SECTION("cut inside a block list item") {
    const std::size_t cut = text.find("initial: [0, 3") + 14;  // vehicles[2], mid-list
    REQUIRE(cut > 14);
    CHECK_THAT(ErrorOf(text.substr(0, cut), path),
               Contains(path + ":" + std::to_string(line_at(cut)) + ": YAML syntax error"));
  }
  SECTION("cut right after a list dash") {
    const std::size_t dash = text.find("  - {id: 7");
    REQUIRE(dash != std::string::npos);
    const std::size_t cut = dash + 4;  // "  - " and nothing after it
    CHECK_THAT(ErrorOf(text.substr(0, cut), path),
               Contains(path + ":" + std::to_string(line_at(dash)) +
                        ": vehicles[3]: expected a mapping, got null"));
  }
  SECTION("cut between two complete sections") {
    // graph.reference is then empty; the error points at the document's first key.
    const std::size_t cut = text.find("graph:");
    const int first_key_line = line_at(text.find("name:"));
    CHECK_THAT(ErrorOf(text.substr(0, cut), path),
               Contains(path + ":" + std::to_string(first_key_line) + ": graph.reference: "));
  }
}

TEST_CASE("unknown and duplicate keys are rejected at every level", "[scenario]") {
  CheckRejected({
      {kBase + "nmae: x\n", 7, "nmae", "unknown key 'nmae'"},
      {kBase + "controller: {gama_c: 0.1}\n", 7, "controller.gama_c",
       "unknown key 'gama_c' (known keys: q_diag, neurons"},
      {kBase + "sensors:\n  camera: {fov: 90}\n", 8, "sensors.camera.fov", "unknown key 'fov'"},
      {kBase + "passages:\n  - {start: [0, 0], end: [1, 0], length: 3}\n", 8, "passages[0].length",
       "unknown key"},
      {kBase + "rates: {control_rate: 10}\n", 7, "rates.control_rate", "unknown key"},
      {"name: t\nvehicles:\n  - {id: 1, leader: true}\n  - {id: 2, ofset: [0, 5]}\n", 4,
       "vehicles[1].ofset", "unknown key 'ofset'"},
      {"name: t\nvehicles: [{id: 1, leader: true}]\ngraph:\n  refrence: [1]\n", 4, "graph.refrence",
       "unknown key"},
      {kBase + "seed: 1\nseed: 2\n", 8, "seed", "duplicate key"},
      {kBase + "controller:\n  kappa: 1\n  kappa: 2\n", 9, "controller.kappa", "duplicate key"},
  });
}

TEST_CASE("values of the wrong type or shape are rejected", "[scenario]") {
  CheckRejected({
      {kBase + "duration_s: abc\n", 7, "duration_s", "expected a number, got 'abc'"},
      {kBase + "duration_s: \"220\"\n", 7, "duration_s",
       "expected a number, got the quoted string '220'"},
      {kBase + "duration_s: 12abc\n", 7, "duration_s", "expected a number, got '12abc'"},
      {kBase + "seed: -1\n", 7, "seed", "expected a non-negative integer, got '-1'"},
      {kBase + "controller: {neurons: 2.5}\n", 7, "controller.neurons",
       "expected an integer, got '2.5'"},
      {kBase + "rates: [100, 20]\n", 7, "rates", "expected a mapping, got a list"},
      {kBase + "rates:\n", 7, "rates", "expected a mapping, got null"},
      {kBase + "name2: x\n", 7, "name2", "unknown key"},
      {kBase + "clock: fast\n", 7, "clock", "expected one of lockstep | realtime, got 'fast'"},
      {kBase + "controller: {basis: rbf}\n", 7, "controller.basis",
       "expected one of gaussian | log-sigmoid, got 'rbf'"},
      {kBase + "obstacles: {center: [1, 2]}\n", 7, "obstacles", "expected a list, got a mapping"},
      {kBase + "obstacles: [{radius: 1}]\n", 7, "obstacles[0].center",
       "required key 'center' is missing"},
      {kBase + "channel: lossy\n", 7, "channel", "expected a mapping, got 'lossy'"},
      {kBase + "vehicle: {mass: [1, 2, 3, 4]}\n", 7, "vehicle.mass",
       "expected a list of 3 numbers, got 4 numbers"},
      {kBase + "controller: {q_diag: 1}\n", 7, "controller.q_diag",
       "expected a list of 6 numbers, got '1'"},
      {kBase + "disturbance: {paper_eq33: yes}\n", 7, "disturbance.paper_eq33",
       "expected true or false, got 'yes'"},
      {"name: [a, b]\nvehicles: []\n", 1, "name", "expected a string, got a list"},
      {"name: t\nvehicles:\n  - {id: 1, leader: true, initial: 5}\n", 3, "vehicles[0].initial",
       "expected a list of 3 numbers, got '5'"},
      {"name: t\nvehicles:\n  - {id: 1, leader: true}\n  - {id: 2, initial: [1, 2]}\n", 4,
       "vehicles[1].initial", "expected a list of 3 numbers, got 2 numbers"},
      {"name: t\nvehicles:\n  - {id: 1, leader: true}\n  - {id: 2, initial: [1, x, 0]}\n", 4,
       "vehicles[1].initial[1]", "expected a number, got 'x'"},
      {"name: t\nvehicles:\n  - {id: one, leader: true}\n", 3, "vehicles[0].id",
       "expected an integer, got 'one'"},
      {"name: t\nvehicles:\n  - {id: 1, leader: 1}\n", 3, "vehicles[0].leader",
       "expected true or false, got '1'"},
      {"name: t\nvehicles: [{id: 1, leader: true}]\ngraph: {senses: {1: 2}}\n", 3, "graph.senses.1",
       "expected a list, got '2'"},
      {kHead + "reference:\n  waypoints:\n    - [0, 0]\n    - [1]\n", 9, "reference.waypoints[1]",
       "expected a list of 2 numbers, got 1 number"},
  });
}

TEST_CASE("non-finite numbers are rejected", "[scenario]") {
  CheckRejected({
      {kBase + "duration_s: .nan\n", 7, "duration_s", "expected a finite number, got .nan"},
      {kBase + "controller: {gamma_c: .inf}\n", 7, "controller.gamma_c",
       "expected a finite number, got .inf"},
      {kBase + "disturbance:\n  current: [0, -.Inf]\n", 8, "disturbance.current[1]",
       "expected a finite number, got -.Inf"},
      {kBase + "rates: {control_hz: nan}\n", 7, "rates.control_hz", "expected a finite number"},
      {kBase + "rates: {control_hz: 1e999}\n", 7, "rates.control_hz", "number out of range: 1e999"},
      {"name: t\nvehicles:\n  - {id: 1, leader: true,\n     initial: [0, 0, .NaN]}\n", 4,
       "vehicles[0].initial[2]", "expected a finite number, got .NaN"},
  });
}

TEST_CASE("out-of-range values are rejected with the value", "[scenario]") {
  CheckRejected({
      {kBase + "duration_s: 0\n", 7, "duration_s", "must be > 0, got 0"},
      {kBase + "rates: {control_hz: -10}\n", 7, "rates.control_hz", "must be > 0, got -10"},
      {kBase + "rates: {acoustic_hz: 0}\n", 7, "rates.acoustic_hz", "must be > 0, got 0"},
      {kBase + "rates: {camera_hz: 200}\n", 7, "rates.camera_hz",
       "200 Hz exceeds control_hz 100 Hz"},
      {kBase + "rates: {integration_step_s: 0.003}\n", 7, "rates.integration_step_s",
       "0.003 s does not divide the control period 0.01 s"},
      {kBase + "rates: {integration_step_s: 0.02}\n", 7, "rates.integration_step_s",
       "does not divide"},
      {kBase + "model: remus-6dof\n", 7, "model",
       "expected one of bluerov1-3dof | bluerov2-heavy-6dof, got 'remus-6dof'"},
      {kBase + "vehicle: {mass: [0, 20, 0.1]}\n", 7, "vehicle.mass[0]", "must be > 0, got 0"},
      {kBase + "vehicle: {damping: [1, -2, 0]}\n", 7, "vehicle.damping[1]", "must be >= 0, got -2"},
      {"name: t\nvehicles:\n  - {id: 0, leader: true}\n", 3, "vehicles[0].id",
       "must be >= 1, got 0"},
      {kHead + "reference: {waypoints: [[0, 0], [10, 0]], speed_mps: 0}\n", 6,
       "reference.speed_mps", "must be > 0, got 0"},
      {kHead + "reference: {waypoints: [[0, 0], [1, 0]], corner_radius_m: -1}\n", 6,
       "reference.corner_radius_m", "must be >= 0, got -1"},
      {kHead + "reference: {waypoints: [[0, 0]]}\n", 6, "reference.waypoints",
       "needs at least 2 waypoints, got 1"},
      {kHead + "reference:\n  waypoints:\n    - [0, 0]\n    - [0, 0]\n", 9,
       "reference.waypoints[1]", "[0, 0] repeats the previous waypoint"},
      {kBase + "controller: {neurons: 0}\n", 7, "controller.neurons", "must be in [1, 64], got 0"},
      {kBase + "controller: {neurons: 65}\n", 7, "controller.neurons",
       "must be in [1, 64], got 65"},
      {kBase + "controller: {q_diag: [1, 1, 1, 1, 0, 1]}\n", 7, "controller.q_diag[4]",
       "must be > 0, got 0"},
      {kBase + "controller: {robust_floor: 1.5}\n", 7, "controller.robust_floor",
       "must be in (0, 1], got 1.5"},
      {kBase + "controller: {robust_floor: 0}\n", 7, "controller.robust_floor",
       "must be in (0, 1], got 0"},
      {kBase + "controller: {w_epsilon: 0}\n", 7, "controller.w_epsilon",
       "must be in (0, 1], got 0"},
      {kBase + "controller: {gamma_w: -0.5}\n", 7, "controller.gamma_w", "must be >= 0, got -0.5"},
      {kBase + "controller: {c_min: 3}\n", 7, "controller.c_min", "3 exceeds c_max 2"},
      {kBase + "controller: {c0: 2.5}\n", 7, "controller.c0", "must be in [1, 2], got 2.5"},
      // c0 keeps its default 1, now below c_min: reported at the section.
      {kBase + "\ncontroller: {c_min: 1.5}\n", 8, "controller.c0", "must be in [1.5, 2], got 1"},
      {kBase + "collision_avoidance: {d_in: 7, d_out: 7}\n", 7, "collision_avoidance.d_in",
       "must be less than d_out, got d_in 7 >= d_out 7"},
      {kBase + "collision_avoidance: {d_in: 0}\n", 7, "collision_avoidance.d_in",
       "must be > 0, got 0"},
      {kBase + "collision_avoidance: {d_in: -1}\n", 7, "collision_avoidance.d_in",
       "must be > 0, got -1"},
      {kBase + "collision_avoidance: {sigma: 0}\n", 7, "collision_avoidance.sigma",
       "must be > 0, got 0"},
      {kBase + "obstacles:\n  - {center: [1, 1]}\n  - {center: [5, 5], radius: 0}\n", 9,
       "obstacles[1].radius", "must be > 0, got 0"},
      {kBase + "obstacle_avoidance: {ramp_length: 0}\n", 7, "obstacle_avoidance.ramp_length",
       "must be > 0, got 0"},
      {kBase + "passages: [{start: [5, 0], end: [5, 0]}]\n", 7, "passages[0].end",
       "[5, 0] coincides with start [5, 0]"},
      {kBase + "passages: [{start: [0, 0], end: [5, 0], width: 2, delta: 2}]\n", 7,
       "passages[0].width", "must exceed delta, got width 2 <= delta 2"},
      {kBase + "formation: {scale_rate: 0}\n", 7, "formation.scale_rate", "must be > 0, got 0"},
      {kBase + "sensors: {camera: {fov_deg: 0}}\n", 7, "sensors.camera.fov_deg",
       "must be in (0, 360], got 0"},
      {kBase + "sensors: {camera: {fov_deg: 361}}\n", 7, "sensors.camera.fov_deg",
       "must be in (0, 360], got 361"},
      {kBase + "sensors: {camera: {noise_pos_m: -0.1}}\n", 7, "sensors.camera.noise_pos_m",
       "must be >= 0, got -0.1"},
      {kBase + "sensors: {sonar_range_m: 0}\n", 7, "sensors.sonar_range_m", "must be > 0, got 0"},
  });
}

TEST_CASE("vehicles must be listed, with unique ids", "[scenario]") {
  CheckRejected({
      {"name: t\nvehicles: []\n", 2, "vehicles", "the list is empty"},
      {"name: t\nseed: 3\n", 1, "vehicles", "required key 'vehicles' is missing"},
      {"seed: 3\nvehicles: [{id: 1, leader: true}]\n", 1, "name", "required key 'name' is missing"},
      {"name: ''\nvehicles: [{id: 1, leader: true}]\n", 1, "name", "must not be empty"},
      {"name: t\nvehicles:\n  - {id: 1, leader: true}\n  - {offset: [0, 5]}\n", 4, "vehicles[1].id",
       "required key 'id' is missing"},
      {"name: t\nvehicles:\n  - {id: 1, leader: true}\n  - {id: 2}\n  - {id: 2}\n", 5,
       "vehicles[2].id", "duplicate id 2 (also vehicles[1], line 4)"},
  });
}

TEST_CASE("exactly one vehicle is the leader", "[scenario]") {
  CheckRejected({
      {"name: t\nvehicles:\n  - {id: 1}\n  - {id: 2}\n", 2, "vehicles",
       "no vehicle has leader: true"},
      {"name: t\nvehicles:\n  - {id: 1, leader: true}\n  - {id: 2, leader: false}\n"
       "  - {id: 3, leader: true}\n",
       5, "vehicles[2].leader", "more than one leader: vehicles 1 and 3"},
  });
}

TEST_CASE("the graph refers only to known vehicles, never to itself", "[scenario]") {
  CheckRejected({
      {kHead + "graph2: {}\n", 6, "graph2", "unknown key"},
      {"name: t\nvehicles: [{id: 1, leader: true}, {id: 2}]\n"
       "graph:\n  reference: [1]\n  senses:\n    2: [1]\n    9: [1]\n",
       7, "graph.senses.9", "unknown vehicle id 9"},
      {"name: t\nvehicles: [{id: 1, leader: true}, {id: 2}]\n"
       "graph:\n  reference: [1]\n  senses:\n    2: [1, 5]\n",
       6, "graph.senses.2[1]", "unknown vehicle id 5"},
      {"name: t\nvehicles: [{id: 1, leader: true}, {id: 2}]\n"
       "graph:\n  reference: [1, 4]\n",
       4, "graph.reference[1]", "unknown vehicle id 4"},
      {"name: t\nvehicles: [{id: 1, leader: true}, {id: 2}]\n"
       "graph:\n  reference: [1]\n  senses:\n    2: [1, 2]\n",
       6, "graph.senses.2[1]", "vehicle 2 cannot sense itself"},
      {"name: t\nvehicles: [{id: 1, leader: true}, {id: 2}]\n"
       "graph:\n  reference: [1]\n  senses:\n    2: [1, 1]\n",
       6, "graph.senses.2[1]", "vehicle 1 listed twice"},
      {"name: t\nvehicles: [{id: 1, leader: true}, {id: 2}]\n"
       "graph:\n  reference: [1]\n  senses:\n    2: [1]\n    02: [1]\n",
       7, "graph.senses.02", "vehicle 2 is listed twice"},
  });
}

TEST_CASE("graph.reference is exactly the leader", "[scenario]") {
  CheckRejected({
      {"name: t\nvehicles: [{id: 1, leader: true}, {id: 2}]\ngraph: {reference: [2]}\n", 3,
       "graph.reference",
       "must be exactly [1] (the leader; only it senses the reference), got [2]"},
      {"name: t\nvehicles: [{id: 1, leader: true}, {id: 2}]\ngraph: {reference: [1, 2]}\n", 3,
       "graph.reference", "must be exactly [1]"},
      {"name: t\nvehicles: [{id: 1, leader: true}, {id: 2}]\ngraph: {reference: []}\n", 3,
       "graph.reference", "got []"},
      // No graph section at all: reported at the top of the document.
      {"\nname: t\nvehicles: [{id: 1, leader: true}]\n", 2, "graph.reference", "got []"},
  });
}

TEST_CASE("every vehicle reaches the reference through the sensing graph", "[scenario]") {
  const std::string vehicles =
      "name: t\nvehicles: [{id: 1, leader: true}, {id: 2}, {id: 3}, {id: 4}]\n";
  // 3 and 4 only sense each other: no information from the leader reaches them.
  const std::string island = ErrorOf(vehicles +
                                     "graph:\n  reference: [1]\n"
                                     "  senses: {2: [1], 3: [4], 4: [3]}\n");
  CHECK_THAT(island, Contains("inline.yaml:3: graph: vehicles [3, 4] cannot reach the reference"));
  // ... naming what they sense and a link that would connect them.
  CHECK_THAT(island, Contains("they sense 3: [4], 4: [3]; the missing link: e.g. "
                              "graph.senses.3: [4, 1]"));
  // Information flows j -> i when i senses j: 1 sensing 2 does not help 2.
  const std::string backwards =
      ErrorOf(vehicles + "graph: {reference: [1], senses: {1: [2], 3: [1], 4: [3]}}\n");
  CHECK_THAT(backwards, Contains("inline.yaml:3: graph: vehicle [2] cannot reach the reference"));
  // A vehicle with no senses entry is cut off.
  const std::string silent =
      ErrorOf(vehicles + "graph: {reference: [1], senses: {2: [1], 3: [2]}}\n");
  CHECK_THAT(silent, Contains("graph: vehicle [4] cannot reach"));
  // Reached through a relay 4 -> 3 -> 2 -> 1: no error from the graph
  // (the missing reference path is the next complaint).
  const std::string relay =
      ErrorOf(vehicles + "graph: {reference: [1], senses: {2: [1], 3: [2], 4: [3]}}\n");
  CHECK_THAT(relay, Contains("reference.waypoints: needs at least 2 waypoints"));
}

TEST_CASE("channel and onboard sections: read, and bad values named", "[scenario][channel]") {
  const Scenario s = ParseScenario(
      kBase +
          "channel:\n"
          "  camera: {delay_s: 0.2, jitter_s: 0.05, loss: 0.3, burst_length: 4}\n"
          "  own_state: {delay_s: 0.01, rate_hz: 50}\n"
          "  acoustic: {loss: 0.1, bit_rate_bps: 256, message_bytes: 16, range_m: 300}\n"
          "onboard: {neighbour_prediction: hold, max_observation_age_s: 2, "
          "own_state_prediction: none}\n",
      kOrigin);
  CHECK(s.channel.camera.delay_s == 0.2);
  CHECK(s.channel.camera.jitter_s == 0.05);
  CHECK(s.channel.camera.loss.rate == 0.3);
  CHECK(s.channel.camera.loss.burst_length == 4);
  CHECK(s.channel.own_state.rate_hz == 50);
  CHECK(s.channel.acoustic.bit_rate_bps == 256);
  CHECK(s.channel.acoustic.message_bytes == 16);
  CHECK(s.channel.acoustic.range_m == 300);
  CHECK(s.onboard.neighbour_prediction == NeighbourPrediction::kHold);
  CHECK(s.onboard.max_observation_age_s == 2);
  CHECK_FALSE(s.onboard.predict_own_state);
  // Defaults are transparent.
  const Scenario d = ParseScenario(kBase, kOrigin);
  CHECK(d.channel.camera.transparent());
  CHECK(d.channel.own_state.transparent());
  CHECK(d.onboard.neighbour_prediction == NeighbourPrediction::kConstantVelocity);
  CHECK(d.onboard.predict_own_state);  // a no-op while own state is fresh

  CheckRejected({
      {kBase + "channel: {camera: {loss: 1}}\n", 7, "channel.camera.loss", "must be in [0, 1)"},
      {kBase + "channel:\n  camera: {loss: 0.9, burst_length: 2}\n", 8,
       "channel.camera.burst_length", "too short"},
      {kBase + "channel:\n  own_state: {delay_s: -0.1}\n", 8, "channel.own_state.delay_s",
       "must be in [0, 60], got -0.1"},
      {kBase + "channel:\n  acoustic: {jitter_s: .nan}\n", 8, "channel.acoustic.jitter_s",
       "finite"},
      {kBase + "channel: {camera: {rate_hz: 5}}\n", 7, "channel.camera.rate_hz", "unknown key"},
      {kBase + "channel: {radio: {}}\n", 7, "channel.radio", "unknown key"},
      {kBase + "onboard: {neighbour_prediction: kalman}\n", 7, "onboard.neighbour_prediction",
       "kalman"},
      {kBase + "onboard: {max_observation_age_s: 0}\n", 7, "onboard.max_observation_age_s",
       "must be > 0"},
      {kBase + "onboard: {own_state_prediction: smith}\n", 7, "onboard.own_state_prediction",
       "smith"},
  });
}

namespace {

// The paper's graph: 1 leads, 2 and 3 sense the leader and each other (4
// lines: text appended to it starts on line 5).
const std::string kPaper =
    "name: paper\n"                                                                     // 1
    "vehicles: [{id: 1, leader: true}, {id: 2}, {id: 3}]\n"                             // 2
    "graph: {reference: [1], senses: {2: [1, 3], 3: [1, 2]}}\n"                         // 3
    "reference: {waypoints: [[0, 6], [0, 12]], speed_mps: 0.3, corner_radius_m: 1}\n";  // 4

}  // namespace

TEST_CASE("faults section: read, and the defaults without it", "[scenario][faults]") {
  const Scenario s = ParseScenario(kPaper +
                                       "faults:\n"
                                       "  stale_after_periods: 5.5\n"
                                       "  leader_successors: [3, 2]\n"
                                       "  on_supervisor_loss: hold\n"
                                       "  rearm: false\n"
                                       "  rearm_fresh_s: 2.5\n",
                                   kOrigin);
  CHECK(s.faults.stale_after_periods == 5.5);
  CHECK(s.faults.leader_successors == std::vector<int>{3, 2});
  CHECK(s.faults.on_supervisor_loss == FaultSpec::SupervisorLoss::kHold);
  CHECK_FALSE(s.faults.rearm);
  CHECK(s.faults.rearm_fresh_s == 2.5);

  const Scenario c = ParseScenario(kPaper + "faults: {on_supervisor_loss: continue}\n", kOrigin);
  CHECK(c.faults.on_supervisor_loss == FaultSpec::SupervisorLoss::kContinue);

  const Scenario d = ParseScenario(kPaper, kOrigin);
  CHECK(d.faults.stale_after_periods == 3.0);
  CHECK(d.faults.leader_successors.empty());
  CHECK(d.faults.on_supervisor_loss == FaultSpec::SupervisorLoss::kContinue);
  CHECK(d.faults.rearm);
  CHECK(d.faults.rearm_fresh_s == 0.5);
  const Scenario e = ParseScenario(kPaper + "faults: {}\n", kOrigin);
  CHECK(e.faults.stale_after_periods == 3.0);
  CHECK(e.faults.rearm);

  // The ends of the ranges are allowed.
  CHECK_NOTHROW(
      ParseScenario(kPaper + "faults: {stale_after_periods: 1, rearm_fresh_s: 0}\n", kOrigin));
  CHECK_NOTHROW(
      ParseScenario(kPaper + "faults: {stale_after_periods: 1000, rearm_fresh_s: 60}\n", kOrigin));
}

TEST_CASE("faults section: bad values are named with their line", "[scenario][faults]") {
  CheckRejected({
      {kPaper + "faults: {leader_successors: [9]}\n", 5, "faults.leader_successors[0]",
       "unknown vehicle id 9"},
      {kPaper + "faults: {leader_successors: [2, 1]}\n", 5, "faults.leader_successors[1]",
       "vehicle 1 is the leader itself"},
      {kPaper + "faults:\n  leader_successors:\n    - 3\n    - 2\n    - 3\n", 9,
       "faults.leader_successors[2]", "vehicle 3 listed twice"},
      {kPaper + "faults: {leader_successors: 2}\n", 5, "faults.leader_successors",
       "expected a list, got '2'"},
      {kPaper + "faults: {leader_successors: [two]}\n", 5, "faults.leader_successors[0]",
       "expected an integer, got 'two'"},
      {kPaper + "faults: {stale_after_periods: 0.5}\n", 5, "faults.stale_after_periods",
       "must be in [1, 1000], got 0.5"},
      {kPaper + "faults:\n  rearm: true\n  stale_after_periods: 1000.5\n", 7,
       "faults.stale_after_periods", "must be in [1, 1000], got 1000.5"},
      {kPaper + "faults: {stale_after_periods: .nan}\n", 5, "faults.stale_after_periods",
       "expected a finite number"},
      {kPaper + "faults: {rearm_fresh_s: -0.1}\n", 5, "faults.rearm_fresh_s",
       "must be in [0, 60], got -0.1"},
      {kPaper + "faults:\n  rearm: false\n  rearm_fresh_s: 61\n", 7, "faults.rearm_fresh_s",
       "must be in [0, 60], got 61"},
      {kPaper + "faults: {on_supervisor_loss: abort}\n", 5, "faults.on_supervisor_loss",
       "expected one of continue | hold, got 'abort'"},
      {kPaper + "faults: {rearm: 1}\n", 5, "faults.rearm", "expected true or false, got '1'"},
      {kPaper + "faults: {stale_after: 3}\n", 5, "faults.stale_after", "unknown key 'stale_after'"},
      {kPaper + "faults: hold\n", 5, "faults", "expected a mapping, got 'hold'"},
  });
}

TEST_CASE("CutOffFromReference: who loses the reference with the lost vehicles",
          "[scenario][faults]") {
  const Scenario paper = ParseScenario(kPaper, kOrigin);
  const Scenario paper_succ = ParseScenario(kPaper + "faults: {leader_successors: [2]}\n", kOrigin);
  using Ids = std::vector<int>;

  // Nobody lost: everyone reaches the reference.
  CHECK(CutOffFromReference(paper, {}).empty());
  CHECK(CutOffFromReference(paper, {3}).empty());  // 2 still senses 1
  // The leader lost: 2 takes over and 3 senses 2.
  CHECK(CutOffFromReference(paper_succ, {1}) == Ids{});
  // Without a successor nobody senses the reference any more.
  CHECK(CutOffFromReference(paper, {1}) == Ids{2, 3});
  // The leader and its only successor lost: every live vehicle.
  CHECK(CutOffFromReference(paper_succ, {1, 2}) == Ids{3});
  CHECK(CutOffFromReference(paper_succ, {2, 1}) == Ids{3});

  // A chain 1 <- 2 <- 3: 3 senses only 2.
  const std::string chain_text =
      "name: chain\n"
      "vehicles: [{id: 1, leader: true}, {id: 2}, {id: 3}]\n"
      "graph: {reference: [1], senses: {2: [1], 3: [2]}}\n"
      "reference: {waypoints: [[0, 0], [10, 0]]}\n";
  const Scenario chain = ParseScenario(chain_text, kOrigin);
  CHECK(CutOffFromReference(chain, {2}) == Ids{3});
  CHECK(CutOffFromReference(chain, {3}).empty());
  // 3 takes over after 1: information flows j -> i when i senses j, and 2
  // senses only the lost leader, so 3 leading does not help 2.
  const Scenario chain_3 =
      ParseScenario(chain_text + "faults: {leader_successors: [3]}\n", kOrigin);
  CHECK(CutOffFromReference(chain_3, {1}) == Ids{2});
  const Scenario chain_2 =
      ParseScenario(chain_text + "faults: {leader_successors: [2]}\n", kOrigin);
  CHECK(CutOffFromReference(chain_2, {1}).empty());
}

TEST_CASE("MakeOnboardConfig passes the faults section on", "[scenario][faults]") {
  const Scenario s = ParseScenario(kPaper +
                                       "rates: {control_hz: 50, camera_hz: 10, "
                                       "integration_step_s: 0.002}\n"
                                       "faults: {stale_after_periods: 4, leader_successors: [3]}\n",
                                   kOrigin);
  const OnboardConfig leader = MakeOnboardConfig(s, 1);
  const OnboardConfig two = MakeOnboardConfig(s, 2);
  const OnboardConfig three = MakeOnboardConfig(s, 3);
  for (const OnboardConfig* c : {&leader, &two, &three}) {
    INFO("drone " << c->id);
    CHECK(c->stale_after_s == Approx(4 * 0.02).epsilon(1e-12));
    CHECK(c->successors == std::vector<int>{3});
    CHECK(c->leader_id == 1);
    CHECK_NOTHROW(OnboardController(*c));
  }
  // The successor gets the mission plan, like the leader; a plain follower not.
  CHECK(three.waypoints == s.reference.waypoints);
  CHECK(three.speed_mps == 0.3);
  CHECK(three.corner_radius_m == 1.0);
  CHECK_FALSE(three.leader);
  CHECK_FALSE(three.senses_reference);
  CHECK(leader.waypoints == s.reference.waypoints);
  CHECK(two.waypoints.empty());

  // The default: three control periods.
  const OnboardConfig d = MakeOnboardConfig(ParseScenario(kPaper, kOrigin), 2);
  CHECK(d.stale_after_s == Approx(3 * 0.01).epsilon(1e-12));
  CHECK(d.successors.empty());
  CHECK(d.waypoints.empty());
}
TEST_CASE("SinglePointsOfFailure: the vehicles whose loss alone cuts others off",
          "[scenario][faults]") {
  const Scenario paper = ParseScenario(kPaper, kOrigin);
  // Without a successor the leader is one; 2 and 3 each see the leader.
  const std::vector<SinglePointOfFailure> p = SinglePointsOfFailure(paper);
  REQUIRE(p.size() == 1);
  CHECK(p[0].lost == 1);
  CHECK(p[0].cut_off == std::vector<int>{2, 3});
  // A successor removes it.
  CHECK(SinglePointsOfFailure(ParseScenario(kPaper + "faults: {leader_successors: [2]}\n", kOrigin))
            .empty());

  // A chain 1 <- 2 <- 3 <- 4 with successor 2: losing 1 is covered, losing
  // 2 cuts 3 and 4 off, losing 3 cuts 4 off.
  const Scenario chain = ParseScenario(
      "name: chain\n"
      "vehicles: [{id: 4}, {id: 1, leader: true}, {id: 3}, {id: 2}]\n"
      "graph: {reference: [1], senses: {2: [1], 3: [2], 4: [3]}}\n"
      "reference: {waypoints: [[0, 0], [10, 0]]}\n"
      "faults: {leader_successors: [2]}\n",
      kOrigin);
  const std::vector<SinglePointOfFailure> c = SinglePointsOfFailure(chain);
  REQUIRE(c.size() == 2);  // by id, whatever the order of the vehicles
  CHECK(c[0].lost == 2);
  CHECK(c[0].cut_off == std::vector<int>{3, 4});
  CHECK(c[1].lost == 3);
  CHECK(c[1].cut_off == std::vector<int>{4});
}

// ---- Formation shapes, shape changes, moving obstacles, repulsion ----

namespace {

// Three vehicles without offsets, the first leg pointing east (7 lines:
// text appended to it starts on line 8).
const std::string kShapeHead =
    "name: shapes\n"                                          // 1
    "vehicles:\n"                                             // 2
    "  - {id: 1, leader: true}\n"                             // 3
    "  - {id: 2}\n"                                           // 4
    "  - {id: 3}\n"                                           // 5
    "graph: {reference: [1], senses: {2: [1], 3: [1, 2]}}\n"  // 6
    "reference: {waypoints: [[0, 0], [0, 10]]}\n";            // 7

/// Smallest distance between two of the offsets (m).
double MinPairDistance(const std::vector<Vector2d>& p) {
  double d = 1e300;
  for (std::size_t a = 0; a < p.size(); ++a)
    for (std::size_t b = a + 1; b < p.size(); ++b) d = std::min(d, (p[a] - p[b]).norm());
  return d;
}

/// Whether `got` holds exactly the points of `want`, each once (to 1e-9 m).
bool IsPermutationOf(const std::vector<Vector2d>& got, const std::vector<Vector2d>& want) {
  if (got.size() != want.size()) return false;
  std::vector<bool> used(want.size(), false);
  for (const Vector2d& g : got) {
    bool found = false;
    for (std::size_t k = 0; k < want.size() && !found; ++k) {
      if (!used[k] && (g - want[k]).norm() < 1e-9) used[k] = found = true;
    }
    if (!found) return false;
  }
  return true;
}

std::vector<Vector2d> OffsetsOf(const Scenario& s) {
  std::vector<Vector2d> out;
  for (const VehicleSpec& v : s.vehicles) out.push_back(v.offset);
  return out;
}

}  // namespace

TEST_CASE("formation.shape sets every offset: the leader in slot 0, the others in order",
          "[scenario][shapes]") {
  // The leader listed second: it still takes slot 0, the others 1, 2, 3 in order.
  const Scenario s = ParseScenario(
      "name: shapes\n"
      "vehicles: [{id: 4}, {id: 1, leader: true}, {id: 2}, {id: 3}]\n"
      "graph: {reference: [1], senses: {2: [1], 3: [1], 4: [1]}}\n"
      "reference: {waypoints: [[0, 0], [0, 10]]}\n"
      "formation: {shape: {kind: line_abreast, spacing: 4}}\n",
      kOrigin);
  REQUIRE(s.formation_shape.has_shape);
  CHECK(s.formation_shape.shape.kind == ShapeKind::kLineAbreast);
  CHECK(s.formation_shape.shape.spacing_m == 4.0);
  // Default heading: the first leg, (0, 0) -> (0, 10) is east.
  CHECK(s.formation_shape.shape.heading_rad == Approx(std::numbers::pi / 2));
  const std::vector<Vector2d> slots = ShapeSlots(s.formation_shape.shape, 4);
  CHECK(s.vehicles[1].offset.isApprox(slots[0]));
  CHECK(s.vehicles[0].offset.isApprox(slots[1]));
  CHECK(s.vehicles[2].offset.isApprox(slots[2]));
  CHECK(s.vehicles[3].offset.isApprox(slots[3]));
  // Line abreast of 4 across an east heading: shape-frame y = +2, −2, +6, −6
  // (starboard is south), so NED (−2, 0), (2, 0), (−6, 0), (6, 0).
  const std::vector<Vector2d> expected = {Vector2d(2, 0), Vector2d(-2, 0), Vector2d(-6, 0),
                                          Vector2d(6, 0)};
  for (std::size_t k = 0; k < 4; ++k) {
    INFO("vehicles[" << k << "]");
    CHECK(s.vehicles[k].offset.x() == Approx(expected[k].x()).margin(1e-12));
    CHECK(s.vehicles[k].offset.y() == Approx(expected[k].y()).margin(1e-12));
  }
  // The schedule holds the offsets, fixed.
  CHECK(s.schedule.size() == 4);
  CHECK(s.schedule.stages().empty());
  CHECK(s.schedule.initial() == OffsetsOf(s));
}

TEST_CASE("formation.shape: heading_deg overrides the first leg, v is the wedge",
          "[scenario][shapes]") {
  const Scenario north = ParseScenario(
      kShapeHead + "formation: {shape: {kind: column, spacing: 5, heading_deg: 0}}\n", kOrigin);
  CHECK(north.formation_shape.shape.heading_rad == 0.0);
  CHECK(north.vehicles[0].offset.isApprox(Vector2d(0, 0)));
  CHECK(north.vehicles[1].offset.isApprox(Vector2d(-5, 0)));
  CHECK(north.vehicles[2].offset.isApprox(Vector2d(-10, 0)));
  const Scenario east =
      ParseScenario(kShapeHead + "formation: {shape: {kind: column, spacing: 5}}\n", kOrigin);
  CHECK(east.vehicles[1].offset.x() == Approx(0.0).margin(1e-12));
  CHECK(east.vehicles[1].offset.y() == Approx(-5.0));  // behind an east heading is west
  const Scenario sw = ParseScenario(
      kShapeHead + "formation: {shape: {kind: column, spacing: 5, heading_deg: -135}}\n", kOrigin);
  CHECK(sw.formation_shape.shape.heading_rad == Approx(-0.75 * std::numbers::pi));
  CHECK(sw.vehicles[2].offset.x() == Approx(10 * std::sqrt(0.5)));
  CHECK(sw.vehicles[2].offset.y() == Approx(10 * std::sqrt(0.5)));

  const Scenario v = ParseScenario(
      kShapeHead + "formation: {shape: {kind: v, spacing: 6, angle_deg: 60}}\n", kOrigin);
  const Scenario wedge = ParseScenario(
      kShapeHead + "formation: {shape: {kind: wedge, spacing: 6, angle_deg: 60}}\n", kOrigin);
  CHECK(v.formation_shape.shape.kind == ShapeKind::kWedge);
  CHECK(v.formation_shape.shape.wedge_angle_deg == 60.0);
  CHECK(OffsetsOf(v) == OffsetsOf(wedge));
  // 60° V heading east: rank-1 slots 6 m back along the arms at ±30°.
  CHECK(v.vehicles[1].offset.x() == Approx(-6 * 0.5));  // starboard arm: south
  CHECK(v.vehicles[1].offset.y() == Approx(-6 * std::sqrt(0.75)));
  CHECK(v.vehicles[2].offset.x() == Approx(6 * 0.5));
  CHECK(v.vehicles[2].offset.y() == Approx(-6 * std::sqrt(0.75)));
}

TEST_CASE("formation.shape: bad values are named with their field path", "[scenario][shapes]") {
  CheckRejected({
      {kShapeHead + "formation: {shape: {kind: arrow}}\n", 8, "formation.shape.kind",
       "expected one of line_abreast | column | wedge | diamond | circle | grid | v, got 'arrow'"},
      {kShapeHead + "formation: {shape: {spacing: 4}}\n", 8, "formation.shape.kind",
       "required key 'kind' is missing"},
      {kShapeHead + "formation:\n  shape: {kind: grid, spacing: 0}\n", 9, "formation.shape.spacing",
       "must be > 0, got 0"},
      {kShapeHead + "formation:\n  shape: {kind: grid, spacing: -2}\n", 9,
       "formation.shape.spacing", "must be > 0, got -2"},
      {kShapeHead + "formation:\n  shape: {kind: wedge, angle_deg: 0}\n", 9,
       "formation.shape.angle_deg", "must be in (0, 180), got 0"},
      {kShapeHead + "formation:\n  shape: {kind: wedge, angle_deg: 180}\n", 9,
       "formation.shape.angle_deg", "must be in (0, 180), got 180"},
      {kShapeHead + "formation:\n  shape: {kind: grid, columns: -1}\n", 9,
       "formation.shape.columns", "must be >= 0, got -1"},
      {kShapeHead + "formation:\n  shape: {kind: grid, rows: 2}\n", 9, "formation.shape.rows",
       "unknown key 'rows'"},
  });
  // The open ends of the angle are just inside.
  CHECK_NOTHROW(
      ParseScenario(kShapeHead + "formation: {shape: {kind: v, angle_deg: 179.9}}\n", kOrigin));
  CHECK_NOTHROW(
      ParseScenario(kShapeHead + "formation: {shape: {kind: v, angle_deg: 0.1}}\n", kOrigin));
}

TEST_CASE("formation.shape and a vehicle's own offset exclude each other", "[scenario][shapes]") {
  CheckRejected({
      {"name: shapes\n"
       "vehicles:\n"
       "  - {id: 1, leader: true}\n"
       "  - {id: 2}\n"
       "  - {id: 3, offset: [0, -5]}\n"
       "graph: {reference: [1], senses: {2: [1], 3: [1, 2]}}\n"
       "reference: {waypoints: [[0, 0], [0, 10]]}\n"
       "formation:\n"
       "  shape: {kind: column}\n",
       5, "vehicles[2].offset", "formation.shape (line 9) sets every offset"},
  });
}

TEST_CASE("formation.changes: a schedule with the optimal slot assignment", "[scenario][shapes]") {
  // A line abreast across north (5 m) changes into a column heading east
  // (5 m). Line: 1 at (0, 0), 2 at (0, 5), 3 at (0, −5). Column slots:
  // c0 (0, 0), c1 (0, −5), c2 (0, −10). Of the 6 assignments the sums of
  // squared moves (in 25 m²) are 5, 9, 3, 11, 5, 9: the unique best is
  // 1 -> c1, 2 -> c0, 3 -> c2 (75 m²), not the identity.
  const Scenario s = ParseScenario(
      kShapeHead +
          "formation:\n"
          "  shape: {kind: line_abreast, spacing: 5, heading_deg: 0}\n"
          "  changes:\n"
          "    - {at_s: 20, duration_s: 30, shape: {kind: column, spacing: 5, heading_deg: 90}}\n",
      kOrigin);
  CHECK(s.vehicles[0].offset.isApprox(Vector2d(0, 0)));
  CHECK(s.vehicles[1].offset.isApprox(Vector2d(0, 5)));
  CHECK(s.vehicles[2].offset.isApprox(Vector2d(0, -5)));
  REQUIRE(s.formation_shape.changes.size() == 1);
  CHECK(s.formation_shape.changes[0].shape.kind == ShapeKind::kColumn);
  REQUIRE(s.schedule.size() == 3);
  REQUIRE(s.schedule.stages().size() == 1);
  const FormationStage& st = s.schedule.stages()[0];
  CHECK(st.at_s == 20.0);
  CHECK(st.duration_s == 30.0);
  CHECK(IsPermutationOf(st.offsets, ShapeSlots(s.formation_shape.changes[0].shape, 3)));
  const std::vector<Vector2d> want = {Vector2d(0, -5), Vector2d(0, 0), Vector2d(0, -10)};
  double moved = 0.0;
  for (std::size_t k = 0; k < 3; ++k) {
    INFO("vehicle index " << k);
    CHECK((st.offsets[k] - want[k]).norm() < 1e-12);
    moved += (st.offsets[k] - s.vehicles[k].offset).squaredNorm();
  }
  CHECK(moved == Approx(75.0));
  // δ(t): the line before, half-way at the middle (smoothstep 0.5), the column after.
  CHECK(s.schedule.Offset(1, 19.9).isApprox(Vector2d(0, 5)));
  CHECK(s.schedule.Offset(1, 35.0).isApprox(Vector2d(0, 2.5)));
  CHECK(s.schedule.Offset(2, 35.0).isApprox(Vector2d(0, -7.5)));
  CHECK(s.schedule.Offset(2, 50.0).isApprox(Vector2d(0, -10)));
  // The default duration is 20 s; a change after another is assigned from its end.
  const Scenario two =
      ParseScenario(kShapeHead +
                        "formation:\n"
                        "  shape: {kind: line_abreast, spacing: 5, heading_deg: 0}\n"
                        "  changes:\n"
                        "    - {at_s: 10, shape: {kind: column, spacing: 5, heading_deg: 90}}\n"
                        "    - {at_s: 30, duration_s: 0, shape: {kind: circle, spacing: 5}}\n",
                    kOrigin);
  REQUIRE(two.schedule.stages().size() == 2);
  CHECK(two.schedule.stages()[0].duration_s == 20.0);
  CHECK(two.schedule.stages()[1].at_s == 30.0);
  CHECK(IsPermutationOf(two.schedule.stages()[1].offsets,
                        ShapeSlots(two.formation_shape.changes[1].shape, 3)));
  // The circle's heading defaults to the first leg too.
  CHECK(two.formation_shape.changes[1].shape.heading_rad == Approx(std::numbers::pi / 2));
}

TEST_CASE("formation.changes: bad timing and missing keys are named", "[scenario][shapes]") {
  const std::string shape = "  shape: {kind: line_abreast, heading_deg: 0}\n";
  CheckRejected({
      {kShapeHead + "formation:\n" + shape +
           "  changes:\n"
           "    - {at_s: 10, duration_s: 20, shape: {kind: column}}\n"
           "    - {at_s: 25, shape: {kind: wedge}}\n",
       12, "formation.changes[1].at_s", "must be in [30, 220], got 25"},
      {kShapeHead + "formation:\n" + shape +
           "  changes:\n"
           "    - {at_s: 300, shape: {kind: column}}\n",
       11, "formation.changes[0].at_s", "must be in [0, 220], got 300"},
      {kShapeHead + "formation:\n" + shape +
           "  changes:\n"
           "    - {at_s: -1, shape: {kind: column}}\n",
       11, "formation.changes[0].at_s", "must be in [0, 220], got -1"},
      {kShapeHead + "formation:\n" + shape +
           "  changes:\n"
           "    - {at_s: 10, duration_s: -5, shape: {kind: column}}\n",
       11, "formation.changes[0].duration_s", "must be >= 0, got -5"},
      {kShapeHead + "formation:\n" + shape +
           "  changes:\n"
           "    - {at_s: 10}\n",
       11, "formation.changes[0].shape", "required key 'shape' is missing"},
      {kShapeHead + "formation:\n" + shape +
           "  changes:\n"
           "    - {shape: {kind: column}}\n",
       11, "formation.changes[0].at_s", "required key 'at_s' is missing"},
      {kShapeHead + "formation:\n" + shape +
           "  changes:\n"
           "    - {at_s: 10, shape: {kind: column, spacing: 0}}\n",
       11, "formation.changes[0].shape.spacing", "must be > 0, got 0"},
      {kShapeHead + "formation:\n" + shape +
           "  changes:\n"
           "    - {at_s: 10, shape: {kind: square}}\n",
       11, "formation.changes[0].shape.kind", "got 'square'"},
  });
  // At the end of the previous change and at the end of the run: accepted.
  CHECK_NOTHROW(ParseScenario(kShapeHead + "formation:\n" + shape +
                                  "  changes:\n"
                                  "    - {at_s: 10, duration_s: 20, shape: {kind: column}}\n"
                                  "    - {at_s: 30, shape: {kind: wedge}}\n"
                                  "    - {at_s: 220, duration_s: 0, shape: {kind: grid}}\n",
                              kOrigin));
}

TEST_CASE("formation.passage_fit: pairwise or lateral", "[scenario][shapes]") {
  CHECK(ParseScenario(kBase, kOrigin).formation.passage_fit ==
        FormationParams::PassageFit::kPairwise);
  CHECK(ParseScenario(kBase + "formation: {passage_fit: pairwise}\n", kOrigin)
            .formation.passage_fit == FormationParams::PassageFit::kPairwise);
  CHECK(
      ParseScenario(kBase + "formation: {passage_fit: lateral}\n", kOrigin).formation.passage_fit ==
      FormationParams::PassageFit::kLateral);
  // Passed on to the drones.
  const Scenario s = ParseScenario(kBase + "formation: {passage_fit: lateral}\n", kOrigin);
  CHECK(MakeOnboardConfig(s, 1).formation_params.passage_fit ==
        FormationParams::PassageFit::kLateral);
  CheckRejected({
      {kBase + "formation: {passage_fit: axial}\n", 7, "formation.passage_fit",
       "expected one of pairwise | lateral, got 'axial'"},
  });
}

TEST_CASE("obstacles[k].velocity: a drifting obstacle, at most 1.5 m/s", "[scenario]") {
  const Scenario s =
      ParseScenario(kBase +
                        "obstacles:\n"
                        "  - {center: [10, 2], radius: 1}\n"
                        "  - {center: [20, -4], radius: 0.5, velocity: [0.3, -0.4]}\n",
                    kOrigin);
  REQUIRE(s.obstacles.size() == 2);
  CHECK(s.obstacles[0].velocity == Vector2d::Zero());
  CHECK_FALSE(s.obstacles[0].moving());
  CHECK(s.obstacles[0].At(100.0) == Vector2d(10, 2));
  CHECK(s.obstacles[1].velocity == Vector2d(0.3, -0.4));
  CHECK(s.obstacles[1].moving());
  CHECK(s.obstacles[1].At(0.0) == Vector2d(20, -4));
  CHECK(s.obstacles[1].At(10.0).isApprox(Vector2d(23, -8)));
  CHECK(s.obstacles[1].At(-5.0).isApprox(Vector2d(18.5, -2)));
  // 1.5 m/s exactly is allowed.
  CHECK_NOTHROW(
      ParseScenario(kBase + "obstacles: [{center: [5, 5], velocity: [0, -1.5]}]\n", kOrigin));
  CheckRejected({
      {kBase + "obstacles:\n  - {center: [1, 1]}\n  - {center: [5, 5], velocity: [-2, 0]}\n", 9,
       "obstacles[1].velocity", "norm must be <= 1.5, got 2"},
      {kBase + "obstacles: [{center: [5, 5], velocity: [0, -1.51]}]\n", 7, "obstacles[0].velocity",
       "norm must be <= 1.5, got 1.51"},
      {kBase + "obstacles: [{center: [5, 5], velocity: [1]}]\n", 7, "obstacles[0].velocity",
       "expected a list of 2 numbers, got 1 number"},
  });
}

TEST_CASE("obstacle_repulsion: read, and bad values named", "[scenario]") {
  const Scenario s =
      ParseScenario(kBase +
                        "obstacle_repulsion: {enabled: true, clearance: 1.5, band: 2.5, gain: 30, "
                        "damping: 12}\n",
                    kOrigin);
  CHECK(s.obstacle_repulsion.enabled);
  CHECK(s.obstacle_repulsion.clearance == 1.5);
  CHECK(s.obstacle_repulsion.band == 2.5);
  CHECK(s.obstacle_repulsion.gain == 30.0);
  CHECK(s.obstacle_repulsion.damping == 12.0);
  const OnboardConfig c = MakeOnboardConfig(s, 2);
  CHECK(c.obstacle_repulsion.enabled);
  CHECK(c.obstacle_repulsion.band == 2.5);
  // Off by default, with the struct's defaults.
  const Scenario d = ParseScenario(kBase, kOrigin);
  CHECK_FALSE(d.obstacle_repulsion.enabled);
  CHECK(d.obstacle_repulsion.band == ObstacleRepulsionParams{}.band);
  // A zero clearance and zero gains are allowed.
  CHECK_NOTHROW(
      ParseScenario(kBase + "obstacle_repulsion: {clearance: 0, gain: 0, damping: 0}\n", kOrigin));
  CheckRejected({
      {kBase + "obstacle_repulsion: {clearance: -1}\n", 7, "obstacle_repulsion.clearance",
       "must be >= 0, got -1"},
      {kBase + "obstacle_repulsion:\n  band: 0\n", 8, "obstacle_repulsion.band",
       "must be > 0, got 0"},
      {kBase + "obstacle_repulsion: {gain: -2}\n", 7, "obstacle_repulsion.gain",
       "must be >= 0, got -2"},
      {kBase + "obstacle_repulsion: {damping: -0.5}\n", 7, "obstacle_repulsion.damping",
       "must be >= 0, got -0.5"},
      {kBase + "obstacle_repulsion: {range: 3}\n", 7, "obstacle_repulsion.range",
       "unknown key 'range' (known keys: enabled, clearance, band, gain, damping)"},
      {kBase + "obstacle_repulsion: {enabled: yes}\n", 7, "obstacle_repulsion.enabled",
       "expected true or false, got 'yes'"},
  });
}

TEST_CASE("obstacle_avoidance.max_shift: above 0, at most 30", "[scenario]") {
  CHECK(ParseScenario(kBase, kOrigin).obstacle_avoidance.max_shift == 30.0);
  const Scenario s = ParseScenario(kBase + "obstacle_avoidance: {max_shift: 6}\n", kOrigin);
  CHECK(s.obstacle_avoidance.max_shift == 6.0);
  CHECK(MakeOnboardConfig(s, 1).obstacle_avoidance.max_shift == 6.0);
  CHECK_NOTHROW(ParseScenario(kBase + "obstacle_avoidance: {max_shift: 30}\n", kOrigin));
  CHECK_NOTHROW(ParseScenario(kBase + "obstacle_avoidance: {max_shift: 0.5}\n", kOrigin));
  CheckRejected({
      {kBase + "obstacle_avoidance: {max_shift: 0}\n", 7, "obstacle_avoidance.max_shift",
       "must be in (0, 30], got 0"},
      {kBase + "obstacle_avoidance: {max_shift: 31}\n", 7, "obstacle_avoidance.max_shift",
       "must be in (0, 30], got 31"},
      {kBase + "obstacle_avoidance: {max_shift: -3}\n", 7, "obstacle_avoidance.max_shift",
       "must be in (0, 30], got -3"},
  });
}

TEST_CASE("shipped scenario wedge-10-field: a 60° V of ten", "[scenario][shapes]") {
  const Scenario s = LoadScenario(std::string(SHOAL_SCENARIOS_DIR) + "/wedge-10-field.yaml");
  REQUIRE(s.vehicles.size() == 10);
  CHECK(CutOffFromReference(s, {}).empty());
  for (const VehicleSpec& v : s.vehicles) {
    INFO("vehicle " << v.id);
    CHECK((v.leader || !s.Senses(v.id).empty()));
  }
  REQUIRE(s.formation_shape.has_shape);
  const ShapeSpec& sh = s.formation_shape.shape;
  CHECK(sh.kind == ShapeKind::kWedge);
  CHECK(sh.spacing_m == 6.0);
  CHECK(sh.wedge_angle_deg == 60.0);
  CHECK(sh.heading_rad == 0.0);  // the first leg points north
  CHECK(IsPermutationOf(OffsetsOf(s), ShapeSlots(sh, 10)));
  CHECK(s.Vehicle(s.LeaderId()).offset.norm() < 1e-12);  // the apex
  CHECK(MinPairDistance(OffsetsOf(s)) >= sh.spacing_m - 1e-9);
  CHECK(s.schedule.stages().empty());
  CHECK(s.formation.passage_fit == FormationParams::PassageFit::kLateral);
  CHECK(s.obstacle_repulsion.enabled);
  CHECK(s.obstacle_avoidance.max_shift == 6.0);
  int moving = 0;
  for (const ObstacleSpec& o : s.obstacles) moving += o.moving() ? 1 : 0;
  CHECK(moving == 1);
}

TEST_CASE("shipped scenario grid-30-column: a 6 x 5 grid changes into a column",
          "[scenario][shapes]") {
  const Scenario s = LoadScenario(std::string(SHOAL_SCENARIOS_DIR) + "/grid-30-column.yaml");
  REQUIRE(s.vehicles.size() == 30);
  CHECK(CutOffFromReference(s, {}).empty());
  REQUIRE(s.formation_shape.has_shape);
  const ShapeSpec& grid = s.formation_shape.shape;
  CHECK(grid.kind == ShapeKind::kGrid);
  CHECK(grid.columns == 6);
  CHECK(IsPermutationOf(OffsetsOf(s), ShapeSlots(grid, 30)));
  CHECK(MinPairDistance(OffsetsOf(s)) >= grid.spacing_m - 1e-9);

  REQUIRE(s.formation_shape.changes.size() == 1);
  const ShapeSpec& column = s.formation_shape.changes[0].shape;
  CHECK(column.kind == ShapeKind::kColumn);
  CHECK(column.spacing_m == 4.0);
  REQUIRE(s.schedule.stages().size() == 1);
  const FormationStage& st = s.schedule.stages()[0];
  CHECK(st.at_s == 40.0);
  CHECK(st.duration_s == 300.0);
  REQUIRE(st.offsets.size() == 30);
  CHECK(IsPermutationOf(st.offsets, ShapeSlots(column, 30)));
  CHECK(MinPairDistance(st.offsets) >= column.spacing_m - 1e-9);
  // The column lies along the axis (north): no lateral extent, and it ends
  // before the run does.
  for (const Vector2d& d : st.offsets) CHECK(std::abs(d.y()) < 1e-9);
  CHECK(st.at_s + st.duration_s < s.duration_s);
}

}  // namespace shoal

// ---- 6-DOF: model bluerov2-heavy-6dof, depths, attitude, heave_q ----

namespace shoal {
namespace {

/// A valid 6-DOF scenario (7 lines) with hooks into vehicle 1, vehicle 2's
/// offset and the reference; `tail` starts on line 8.
std::string Six(const std::string& v1, const std::string& v2_offset, const std::string& ref,
                const std::string& tail = "") {
  return "name: t\n"                     // 1
         "model: bluerov2-heavy-6dof\n"  // 2
         "vehicles:\n"                   // 3
         "  - {id: 1, leader: true" +
         v1 +
         "}\n"  // 4
         "  - {id: 2, offset: " +
         v2_offset +
         "}\n"                                          // 5
         "graph: {reference: [1], senses: {2: [1]}}\n"  // 6
         "reference: {waypoints: [[0, 0], [10, 0]]" +
         ref + "}\n"  // 7
         + tail;
}

}  // namespace

TEST_CASE("model bluerov2-heavy-6dof is accepted, an unknown model lists both",
          "[scenario][6dof]") {
  const Scenario s = ParseScenario(kBase + "model: bluerov2-heavy-6dof\n", kOrigin);
  CHECK(s.model == "bluerov2-heavy-6dof");
  CHECK(s.six_dof());
  CHECK_FALSE(ParseScenario(kBase, kOrigin).six_dof());  // the default is the paper's 3-DOF model
  CheckRejected({
      {kBase + "model: remus-6dof\n", 7, "model",
       "expected one of bluerov1-3dof | bluerov2-heavy-6dof, got 'remus-6dof'"},
  });
}

TEST_CASE("6-DOF: offset [x, y, z] sets the depth offset, initial_depth is read",
          "[scenario][6dof]") {
  const Scenario s =
      ParseScenario(Six(", initial_depth: 2.5", "[0, 5, 1.5]", ", depth_m: 3"), kOrigin);
  REQUIRE(s.vehicles.size() == 2);
  CHECK(s.vehicles[0].initial_depth == 2.5);
  CHECK(s.vehicles[0].depth_offset == 0.0);
  CHECK(s.vehicles[1].initial_depth == 0.0);
  CHECK(s.vehicles[1].offset == Vector2d(0, 5));
  CHECK(s.vehicles[1].depth_offset == 1.5);
  CHECK(s.reference.depth.initial_m == 3.0);
  CHECK(s.reference.depth.changes.empty());
  // The on-board config carries δz and the heave law.
  const OnboardConfig c = MakeOnboardConfig(s, 2);
  REQUIRE(c.formation.size() == 2);
  CHECK(c.formation[1].id == 2);
  CHECK(c.formation[1].depth_offset == 1.5);
  CHECK(c.heave.enabled);
  CHECK(c.heave.depth.initial_m == 3.0);
  // Two numbers: no depth offset.
  CHECK(ParseScenario(Six("", "[0, 5]", ""), kOrigin).vehicles[1].depth_offset == 0.0);
  CheckRejected({
      {Six("", "[0, 5, 1, 2]", ""), 5, "vehicles[1].offset", "expected a list of 2 numbers, got 4"},
  });
}

TEST_CASE("3-DOF model: any depth is rejected, naming the field and the 6-DOF model",
          "[scenario][6dof]") {
  const std::string need = "a depth needs model bluerov2-heavy-6dof";
  CheckRejected({
      {"name: t\nvehicles:\n  - {id: 1, leader: true, initial_depth: 2}\n  - {id: 2, offset: [0, "
       "5]}\n"
       "graph: {reference: [1], senses: {2: [1]}}\nreference: {waypoints: [[0, 0], [10, 0]]}\n",
       3, "vehicles[0].initial_depth", need},
      {"name: t\nvehicles:\n  - {id: 1, leader: true}\n  - {id: 2, offset: [0, 5, 1]}\n"
       "graph: {reference: [1], senses: {2: [1]}}\nreference: {waypoints: [[0, 0], [10, 0]]}\n",
       4, "vehicles[1].offset[2]", need},
      {kHead + "reference: {waypoints: [[0, 0], [10, 0]], depth_m: 3}\n", 6, "reference.depth_m",
       need},
      // Any depth change, even one to the surface.
      {kHead + "reference:\n  waypoints: [[0, 0], [10, 0]]\n  depth_changes:\n"
               "    - {at_s: 5, to_m: 0, duration_s: 1}\n",
       9, "reference.depth_changes[0]", "a depth change needs model bluerov2-heavy-6dof"},
  });
  // Zeros are the 3-DOF model's own values.
  CHECK_NOTHROW(
      ParseScenario("name: t\nvehicles:\n  - {id: 1, leader: true, initial_depth: 0}\n  - {id: 2, "
                    "offset: [0, 5, 0]}\n"
                    "graph: {reference: [1], senses: {2: [1]}}\nreference: {waypoints: [[0, 0], "
                    "[10, 0]], depth_m: 0}\n",
                    kOrigin));
}

TEST_CASE("6-DOF: depths lie in [0, 100] m, depth offsets in [-100, 100] m", "[scenario][6dof]") {
  CHECK_NOTHROW(ParseScenario(Six(", initial_depth: 100", "[0, 5]", ", depth_m: 100"), kOrigin));
  CHECK_NOTHROW(ParseScenario(Six(", initial_depth: 0", "[0, 5]", ", depth_m: 0"), kOrigin));
  CheckRejected({
      {Six(", initial_depth: 101", "[0, 5]", ""), 4, "vehicles[0].initial_depth",
       "must be in [0, 100], got 101"},
      {Six(", initial_depth: -0.5", "[0, 5]", ""), 4, "vehicles[0].initial_depth",
       "must be in [0, 100], got -0.5"},
      {Six("", "[0, 5]", ", depth_m: 100.5"), 7, "reference.depth_m",
       "must be in [0, 100], got 100.5"},
      {Six("", "[0, 5]", ", depth_m: -1"), 7, "reference.depth_m", "must be in [0, 100], got -1"},
      {Six("", "[0, 5]", ", depth_changes: [{at_s: 10, to_m: 120}]"), 7,
       "reference.depth_changes[0].to_m", "must be in [0, 100], got 120"},
      {Six("", "[0, 5, 150]", ""), 5, "vehicles[1].offset[2]", "must be in [-100, 100], got 150"},
  });
}

TEST_CASE("6-DOF: depth changes are read, in order, within the run", "[scenario][6dof]") {
  const Scenario s = ParseScenario(Six("", "[0, 5]",
                                       ", depth_m: 3, depth_changes: [{at_s: 80, to_m: 8, "
                                       "duration_s: 40}, {at_s: 120, to_m: 5}]"),
                                   kOrigin);
  REQUIRE(s.reference.depth.changes.size() == 2);
  CHECK(s.reference.depth.changes[0].at_s == 80.0);
  CHECK(s.reference.depth.changes[0].to_m == 8.0);
  CHECK(s.reference.depth.changes[0].duration_s == 40.0);
  CHECK(s.reference.depth.changes[1].at_s == 120.0);       // right where the first one ends
  CHECK(s.reference.depth.changes[1].duration_s == 30.0);  // the default
  double z = 0, zr = 0;
  s.reference.depth.At(100.0, z, zr);  // halfway through the first change
  CHECK(z == Approx(5.5));
  CHECK(zr == Approx(1.875 * 5.0 / 40.0));
  CheckRejected({
      // Overlapping: the second starts before the first is over (80 + 40 = 120).
      {Six("", "[0, 5]",
           ", depth_m: 3, depth_changes: [{at_s: 80, to_m: 8, duration_s: 40}, {at_s: 100, to_m: "
           "5}]"),
       7, "reference.depth_changes[1].at_s", "must be in [120, 220], got 100"},
      // After the run (duration_s 220 by default).
      {Six("", "[0, 5]", ", depth_changes: [{at_s: 230, to_m: 5}]"), 7,
       "reference.depth_changes[0].at_s", "must be in [0, 220], got 230"},
      {Six("", "[0, 5]", ", depth_changes: [{at_s: -1, to_m: 5}]"), 7,
       "reference.depth_changes[0].at_s", "must be in [0, 220], got -1"},
      {Six("", "[0, 5]", ", depth_changes: [{at_s: 10, to_m: 5, duration_s: -2}]"), 7,
       "reference.depth_changes[0].duration_s", "got -2"},
      {Six("", "[0, 5]", ", depth_changes: [{at_s: 10}]"), 7, "reference.depth_changes[0].to_m",
       "required key 'to_m' is missing"},
      {Six("", "[0, 5]", ", depth_changes: [{to_m: 10}]"), 7, "reference.depth_changes[0].at_s",
       "required key 'at_s' is missing"},
  });
}

TEST_CASE("6-DOF: a depth offset that puts a vehicle above the surface is rejected",
          "[scenario][6dof]") {
  // Reference at 3 m: an offset of −3 m is the surface itself, −4 m above it.
  CHECK_NOTHROW(ParseScenario(Six("", "[0, 5, -3]", ", depth_m: 3"), kOrigin));
  CheckRejected({
      {Six("", "[0, 5, -4]", ", depth_m: 3"), 5, "vehicles[1].offset[2]",
       "puts the vehicle above the surface (reference depth 3 m + offset -4 m)"},
      // The shallowest depth of the whole profile counts.
      {Six("", "[0, 5, -2.5]", ", depth_m: 3, depth_changes: [{at_s: 10, to_m: 2}]"), 5,
       "vehicles[1].offset[2]",
       "puts the vehicle above the surface (reference depth 2 m + offset -2.5 m)"},
      // The default reference depth is the surface: any negative offset.
      {Six("", "[0, 5, -0.1]", ""), 5, "vehicles[1].offset[2]", "above the surface"},
  });
}

// The reference plus a depth offset stays within the 100 m a scenario may ask
// for: a reference at 98 m with an offset of +5 m would send a vehicle to 103 m.
TEST_CASE("6-DOF: a depth offset that sends a vehicle below 100 m is rejected",
          "[scenario][6dof]") {
  const std::string msg = ErrorOf(Six("", "[0, 5, 5]", ", depth_m: 98"));
  INFO("message: " << msg);
  REQUIRE_FALSE(msg.empty());
  CHECK_THAT(msg, Contains(kOrigin + ":5: vehicles[1].offset[2]: "));
  CHECK_THAT(msg, Contains("below 100 m"));
}

TEST_CASE("attitude needs the 6-DOF model, vehicle describes only the 3-DOF model",
          "[scenario][6dof]") {
  CheckRejected({
      {kBase + "attitude: {hold_level: false}\n", 7, "attitude",
       "roll and pitch exist only in model bluerov2-heavy-6dof"},
      {Six("", "[0, 5]", "", "vehicle: {mass: [13, 20, 0.1]}\n"), 8, "vehicle",
       "mass, damping and tau_max describe bluerov1-3dof; bluerov2-heavy-6dof has its published "
       "parameters"},
      {Six("", "[0, 5]", "", "attitude: {k_angle: -1}\n"), 8, "attitude.k_angle",
       "must be >= 0, got -1"},
      {Six("", "[0, 5]", "", "attitude: {k_rate: -0.5}\n"), 8, "attitude.k_rate",
       "must be >= 0, got -0.5"},
  });
  const Scenario d = ParseScenario(Six("", "[0, 5]", ""), kOrigin);
  CHECK(d.attitude.hold_level);
  CHECK(d.attitude.k_angle == 40.0);
  CHECK(d.attitude.k_rate == 8.0);
  const Scenario s = ParseScenario(
      Six("", "[0, 5]", "", "attitude: {hold_level: false, k_angle: 20, k_rate: 4}\n"), kOrigin);
  CHECK_FALSE(s.attitude.hold_level);
  CHECK(s.attitude.k_angle == 20.0);
  CHECK(s.attitude.k_rate == 4.0);
}

TEST_CASE("controller.heave_q: read, passed to the heave law, non-positive rejected",
          "[scenario][6dof]") {
  CHECK(ParseScenario(Six("", "[0, 5]", ""), kOrigin).controller.heave_q == Vector2d(25, 1));
  const Scenario s =
      ParseScenario(Six("", "[0, 5]", "", "controller: {heave_q: [16, 2]}\n"), kOrigin);
  CHECK(s.controller.heave_q == Vector2d(16, 2));
  const OnboardConfig c = MakeOnboardConfig(s, 1);
  CHECK(c.heave.enabled);
  CHECK(c.heave.q_z == 16.0);
  CHECK(c.heave.q_w == 2.0);
  CHECK(c.heave.net_weight_n == Approx(13.5 * 9.82 - 1000.0 * 9.82 * 0.0134));
  CHECK(c.heave.mass_z == Approx(13.5 + 18.68));
  CheckRejected({
      {Six("", "[0, 5]", "", "controller: {heave_q: [0, 1]}\n"), 8, "controller.heave_q[0]",
       "must be > 0, got 0"},
      {Six("", "[0, 5]", "", "controller: {heave_q: [1, -1]}\n"), 8, "controller.heave_q[1]",
       "must be > 0, got -1"},
      {Six("", "[0, 5]", "", "controller: {heave_q: [1, 2, 3]}\n"), 8, "controller.heave_q",
       "expected a list of 2 numbers, got 3"},
  });
}

TEST_CASE("shipped scenario bluerov2-depth: three 6-DOF vehicles, two depth changes",
          "[scenario][6dof]") {
  const Scenario s = LoadScenario(std::string(SHOAL_SCENARIOS_DIR) + "/bluerov2-depth.yaml");
  CHECK(s.six_dof());
  REQUIRE(s.vehicles.size() == 3);
  CHECK(s.vehicles[0].depth_offset == 0.0);
  CHECK(s.vehicles[1].depth_offset == 1.0);
  CHECK(s.vehicles[2].depth_offset == -1.0);
  CHECK(s.vehicles[0].initial_depth == 2.5);
  CHECK(s.vehicles[1].initial_depth == 4.5);
  CHECK(s.vehicles[2].initial_depth == 1.5);
  CHECK(s.reference.depth.initial_m == 3.0);
  REQUIRE(s.reference.depth.changes.size() == 2);
  CHECK(s.reference.depth.changes[0].at_s == 80.0);
  CHECK(s.reference.depth.changes[0].to_m == 8.0);
  CHECK(s.reference.depth.changes[0].duration_s == 40.0);
  CHECK(s.reference.depth.changes[1].at_s == 150.0);
  CHECK(s.reference.depth.changes[1].to_m == 5.0);
  CHECK(s.reference.depth.changes[1].duration_s == 30.0);
  CHECK(s.attitude.hold_level);  // not set in the file: the autopilot's default
  CHECK(CutOffFromReference(s, {}).empty());
  double z = 0, zr = 0;
  s.reference.depth.At(220.0, z, zr);
  CHECK(z == 5.0);
  CHECK(zr == 0.0);
  for (const VehicleSpec& v : s.vehicles) {
    INFO("vehicle " << v.id);
    CHECK(MakeOnboardConfig(s, v.id).heave.enabled);
  }
}

}  // namespace shoal

namespace shoal {

TEST_CASE("MakeOnboardConfig gives the own-state prediction the vehicle's model",
          "[scenario][own_state]") {
  const Scenario s = ParseScenario(kPaper + "onboard: {own_state_prediction: none}\n", kOrigin);
  const OnboardConfig c = MakeOnboardConfig(s, 2);
  CHECK_FALSE(c.predict_own_state);
  CHECK(c.own_model.mass_diag == s.vehicle.mass_diag);
  CHECK(c.own_model.damping_linear == s.vehicle.damping_diag);
  CHECK(c.own_model.damping_quadratic.isZero());
  CHECK(c.own_model.tau_max == s.vehicle.tau_max);
  CHECK(MakeOnboardConfig(ParseScenario(kPaper, kOrigin), 2).predict_own_state);
  // 6-DOF: surge, sway and yaw of the BlueROV2 Heavy, its quadratic damping,
  // and what its eight thrusters deliver on each axis.
  const Scenario six = ParseScenario(Six("", "[0, 5]", ""), kOrigin);
  const OnboardConfig h = MakeOnboardConfig(six, 2);
  CHECK(h.own_model.mass_diag == h.mass_diag);
  CHECK(h.own_model.damping_quadratic[0] == six.vehicle6.quadratic_damping[0]);
  CHECK(h.own_model.damping_quadratic[2] == six.vehicle6.quadratic_damping[5]);
  const Vector6d cap = ThrusterAllocation(six.vehicle6).Capacity();
  CHECK(h.own_model.tau_max == Vector3d(cap[0], cap[1], cap[5]));
}

}  // namespace shoal
