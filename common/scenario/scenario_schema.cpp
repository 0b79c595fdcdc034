// SPDX-License-Identifier: Apache-2.0
// The scenario schema: every key of a scenario file, once. Each table binds
// its keys to the members of the structs in scenario.hpp (and the parameter
// structs of common/control, common/model, common/channel), whose
// initialisers are the defaults. Here: the top level and its own sections
// (rates, vehicle, vehicles, attitude, graph, reference, onboard, faults);
// the control law's sections are in scenario_schema_control.cpp, the
// world's in scenario_schema_world.cpp. The checks that involve more than
// one key are in scenario.cpp; the last column of the reference names them.

#include "scenario/scenario_schema.hpp"

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

namespace shoal {

using schema::AtLeast;
using schema::Closed;
using schema::Node;
using schema::NonNegative;
using schema::Positive;
using schema::Range;
using schema::Reader;
using schema::Section;

namespace {

/// A depth offset δz_i (m, down): within the depths a scenario may ask for.
Range DepthOffsetRange() { return Closed(-kMaxDepthM, kMaxDepthM); }

const Section<RatesSpec>& Rates() {
  using F = schema::Fields<RatesSpec>;
  static const Section<RatesSpec> table(
      "How often things happen (see architecture.md, \"Rates\").",
      {F::Number("control_hz", &RatesSpec::control_hz, Positive(), "Hz", "the control law's rate"),
       F::Number("camera_hz", &RatesSpec::camera_hz, Positive(), "Hz",
                 "neighbour observations; at most `control_hz`"),
       F::Number("integration_step_s", &RatesSpec::integration_step_s, Positive(), "s",
                 "the plant's RK4 step; must divide the control period (a whole number of steps "
                 "per period)"),
       F::Number("acoustic_hz", &RatesSpec::acoustic_hz, Positive(), "Hz",
                 "how often the leader sends its formation messages")});
  return table;
}

const Section<VehicleParams>& Vehicle() {
  using F = schema::Fields<VehicleParams>;
  static const Section<VehicleParams> table(
      "The BlueROV-1 of eq. 31, shared by every vehicle. 3-DOF only: not allowed with "
      "`bluerov2-heavy-6dof`, which has its published parameters.",
      {F::Vector<3>("mass", &VehicleParams::mass_diag, "[surge, sway, yaw]", Positive(),
                    "kg, kg, kg·m²", "M = M_RB + M_A, diagonal"),
       F::Vector<3>("damping", &VehicleParams::damping_diag, "[surge, sway, yaw]", NonNegative(),
                    "N·s/m, N·s/m, N·m·s", "linear damping D, diagonal; it opposes the velocity"),
       F::Vector<3>("tau_max", &VehicleParams::tau_max, "[surge, sway, yaw]", Positive(),
                    "N, N, N·m", "thrust limit |τ| per body axis")});
  return table;
}

/// vehicles[].offset: [x, y], or [x, y, z] with the depth offset.
schema::Entry<VehicleSpec> OffsetEntry() {
  auto e = schema::Fields<VehicleSpec>::Make(
      "offset", "[x, y] or [x, y, z]", "z: " + DepthOffsetRange().Reference(), "m",
      "the formation offset δ_i, NED; z is the depth offset (down, 6-DOF only), and the "
      "reference depth plus z must stay within [0, 100] m; not with `formation.shape`");
  e.read = [](Reader& r, const Node& n, const std::string& p, VehicleSpec& v) {
    if (r.ListSize(n) == 3) {
      const Vector3d xyz = r.Vector<3>(n, p);
      v.offset = xyz.head<2>();
      v.depth_offset = xyz.z();
      schema::CheckNumber(r, schema::Index(p, 2), DepthOffsetRange(), v.depth_offset);
    } else {
      v.offset = r.Vector<2>(n, p);
    }
  };
  e.show = [](const VehicleSpec& v) { return schema::FormatVector<2>(v.offset); };
  e.check = [](const Reader& r, const std::string& p, const VehicleSpec& v) {
    schema::CheckNumber(r, schema::Index(p, 2), DepthOffsetRange(), v.depth_offset);
  };
  return e;
}

const Section<VehicleSpec>& Vehicles() {
  using F = schema::Fields<VehicleSpec>;
  static const Section<VehicleSpec> table(
      "One vehicle each; at least one, exactly one with `leader: true`.",
      {F::Integer("id", &VehicleSpec::id, AtLeast(1), "", "unique").Required(),
       F::Flag("leader", &VehicleSpec::leader, "the vehicle that senses the reference"),
       F::Vector<3>("initial", &VehicleSpec::initial, "[x, y, ψ]", Range(), "m, m, rad",
                    "η(0), NED"),
       F::Vector<3>("initial_nu", &VehicleSpec::initial_nu, "[u, v, r]", Range(), "m/s, m/s, rad/s",
                    "ν(0), body frame"),
       F::Number("initial_depth", &VehicleSpec::initial_depth, Closed(0.0, kMaxDepthM), "m",
                 "depth at t = 0, NED z (down); 6-DOF only"),
       OffsetEntry()});
  return table;
}

const Section<AttitudeSpec>& Attitude() {
  using F = schema::Fields<AttitudeSpec>;
  static const Section<AttitudeSpec> table(
      "The 6-DOF vehicle's own autopilot on roll and pitch (ArduSub's stabilise mode): "
      "K = −k_angle·φ − k_rate·p, and the same for pitch, added before the thrust allocation at "
      "every integration step. 6-DOF only.",
      {F::Flag("hold_level", &AttitudeSpec::hold_level,
               "false: roll and pitch passive (restoring moment only)"),
       F::Number("k_angle", &AttitudeSpec::k_angle, NonNegative(), "N·m/rad", "angle gain"),
       F::Number("k_rate", &AttitudeSpec::k_rate, NonNegative(), "N·m·s/rad", "rate gain")});
  return table;
}

/// graph.senses: {i: [j, ...]}.
schema::Entry<GraphSpec> SensesEntry() {
  auto e = schema::Fields<GraphSpec>::Make(
      "senses", "{i: [j, …]}", "", "",
      "i senses j (a_ij = 1); known ids, no vehicle senses itself, none listed twice; every "
      "vehicle must reach the reference through a chain of `senses`");
  e.read = [](Reader& r, const Node& n, const std::string& p, GraphSpec& g) {
    r.Entries(n, p, [&](const Node& key, const Node& list, const std::string& child) {
      const int id = r.Int(key, child);
      if (g.senses.count(id)) r.Fail(child, "vehicle " + std::to_string(id) + " is listed twice");
      g.senses[id] = r.IntList(list, child);
    });
  };
  e.show = [](const GraphSpec& g) { return g.senses.empty() ? "{}" : ""; };
  return e;
}

const Section<GraphSpec>& Graph() {
  using F = schema::Fields<GraphSpec>;
  static const Section<GraphSpec> table(
      "The sensing graph: whose consensus each drone keeps (not whom it avoids).",
      {F::Ids("reference", &GraphSpec::reference,
              "must be exactly `[<leader id>]`: only the leader senses the reference (a_iL)"),
       SensesEntry()});
  return table;
}

const Section<DepthChange>& DepthChanges() {
  using F = schema::Fields<DepthChange>;
  static const Section<DepthChange> table(
      "One change of the reference's depth (6-DOF only), with the quintic time law of the shape "
      "changes.",
      {F::Number("at_s", &DepthChange::at_s, Range(), "s",
                 "start, run time; within [end of the previous change, the run's `duration_s`]")
           .Required(),
       F::Number("to_m", &DepthChange::to_m, Closed(0.0, kMaxDepthM), "m", "the depth it ends at")
           .Required(),
       F::Number("duration_s", &DepthChange::duration_s, Closed(0.0, 1e6), "s",
                 "length of the change")});
  return table;
}

const Section<ReferenceSpec>& Reference() {
  using F = schema::Fields<ReferenceSpec>;
  static const Section<ReferenceSpec> table(
      "The reference path the leader follows: waypoints joined by straight legs.",
      {F::Points<2>("waypoints", &ReferenceSpec::waypoints, "list of [x, y]", "m",
                    "NED; at least 2, none repeating the previous one"),
       F::Number("speed_mps", &ReferenceSpec::speed_mps, Positive(), "m/s", "along the path"),
       F::Number("corner_radius_m", &ReferenceSpec::corner_radius_m, NonNegative(), "m",
                 "corners are rounded by circular arcs"),
       F::Number(
           "depth_m", [](auto& r) -> auto& { return r.depth.initial_m; }, Closed(0.0, kMaxDepthM),
           "m", "depth at t = 0, NED z (down); 6-DOF only"),
       F::ListOf(
           "depth_changes", [](auto& r) -> auto& { return r.depth.changes; }, DepthChanges(),
           "in order of `at_s`; 6-DOF only")});
  return table;
}

const Section<OnboardSpec>& Onboard() {
  using F = schema::Fields<OnboardSpec>;
  static const Section<OnboardSpec> table(
      "How a drone uses what it receives.",
      {F::Choice("neighbour_prediction", &OnboardSpec::neighbour_prediction,
                 std::vector<std::pair<std::string_view, NeighbourPrediction>>{
                     {"constant_velocity", NeighbourPrediction::kConstantVelocity},
                     {"hold", NeighbourPrediction::kHold}},
                 "predict each neighbour forward by its image's age, or hold the image as taken"),
       F::Choice("own_state_prediction", &OnboardSpec::predict_own_state,
                 std::vector<std::pair<std::string_view, bool>>{{"model", true}, {"none", false}},
                 "predict the own state over its sensor delay with the drone's own model, or use "
                 "it as delivered (safety.md)"),
       F::Number("max_observation_age_s", &OnboardSpec::max_observation_age_s, Positive(), "s",
                 "older neighbour observations are not used")});
  return table;
}

const Section<FaultSpec>& Faults() {
  using F = schema::Fields<FaultSpec>;
  static const Section<FaultSpec> table(
      "What the swarm does when a process dies or its data goes bad (see faults.md).",
      {F::Number("stale_after_periods", &FaultSpec::stale_after_periods, Closed(1.0, 1000.0),
                 "control periods", "own-state data older than this: zero thrust, STALE"),
       F::Ids("leader_successors", &FaultSpec::leader_successors,
              "who takes over the reference, in order; known ids, not the leader, none twice"),
       F::Choice("on_supervisor_loss", &FaultSpec::on_supervisor_loss,
                 std::vector<std::pair<std::string_view, FaultSpec::SupervisorLoss>>{
                     {"continue", FaultSpec::SupervisorLoss::kContinue},
                     {"hold", FaultSpec::SupervisorLoss::kHold}},
                 "go on (a new supervisor may attach), or the leader holds the reference"),
       F::Flag("rearm", &FaultSpec::rearm, "the supervisor arms a drone that rejoins"),
       F::Number("rearm_fresh_s", &FaultSpec::rearm_fresh_s, Closed(0.0, 60.0), "s",
                 "fresh data a rejoining drone needs first, in run seconds")});
  return table;
}

}  // namespace

const Section<Scenario>& ScenarioSchema() {
  using F = schema::Fields<Scenario>;
  using S = Scenario;
  static const Section<Scenario> table(
      "A scenario file is one YAML mapping with at least `name` and `vehicles`.",
      {F::Text("name", &S::name, true, "names the run").Required(),
       F::Unsigned("seed", &S::seed, "seeds the sensor noise and every channel link"),
       F::Number("duration_s", &S::duration_s, Positive(), "s", "simulated time of the run"),
       F::Choice("clock", &S::clock,
                 std::vector<std::pair<std::string_view, ClockMode>>{
                     {"lockstep", ClockMode::kLockstep}, {"realtime", ClockMode::kRealtime}},
                 "the launcher's `--clock` overrides it"),
       F::Nested("rates", &S::rates, Rates(), "control, camera, integration and acoustic rates"),
       F::Choice("model", &S::model,
                 std::vector<std::pair<std::string_view, std::string>>{
                     {kModelBlueRov1, std::string(kModelBlueRov1)},
                     {kModelBlueRov2, std::string(kModelBlueRov2)}},
                 "the paper's 3-DOF model (eq. 31), or the 6-DOF BlueROV2 Heavy"),
       F::Nested("vehicle", &S::vehicle, Vehicle(), "3-DOF only"),
       F::ListOf("vehicles", &S::vehicles, Vehicles(), "the drones; up to 64").Required(),
       F::Nested("attitude", &S::attitude, Attitude(), "6-DOF only"),
       F::Nested("graph", &S::graph, Graph(), "who senses whom"),
       F::Nested("reference", &S::reference, Reference(), "the leader's reference path"),
       F::Nested("controller", &S::controller, ControllerSchema(), "the DANNC gains"),
       F::Nested("collision_avoidance", &S::collision_avoidance, CollisionAvoidanceSchema(),
                 "the potential between vehicles"),
       F::ListOf("obstacles", &S::obstacles, ObstaclesSchema(), "circular obstacles"),
       F::Nested("obstacle_avoidance", &S::obstacle_avoidance, ObstacleAvoidanceSchema(),
                 "the Bézier detour of the reference"),
       F::Nested("obstacle_repulsion", &S::obstacle_repulsion, ObstacleRepulsionSchema(),
                 "each drone's own repulsion from obstacles"),
       F::ListOf("passages", &S::passages, PassagesSchema(), "narrow areas"),
       F::Nested("formation", schema::kSelf, FormationSchema(),
                 "shrinking, shapes and shape changes"),
       F::Nested("disturbance", &S::disturbance, DisturbanceSchema(), "eq. 33 and a current"),
       F::Nested("sensors", &S::sensors, SensorsSchema(), "camera, sonar and passage sensing"),
       F::Nested("channel", &S::channel, ChannelSchema(), "loss, delay and jitter of the links"),
       F::Nested("onboard", &S::onboard, Onboard(), "prediction of what a drone receives"),
       F::Nested("faults", &S::faults, Faults(), "failsafes and successors")});
  return table;
}

schema::SectionDoc DescribeScenarioSchema() { return ScenarioSchema().Describe(Scenario{}, ""); }

std::string ScenarioReferenceMarkdown() {
  const std::string preamble =
      "# Scenario reference\n"
      "\n"
      "<!-- Generated from common/scenario/scenario_schema.cpp by `shoal-sim --schema-markdown`; "
      "do not edit. The test docs:scenario_reference fails when this file and the schema "
      "differ. -->\n"
      "\n"
      "Every key a scenario file may hold, as the loader reads and checks it. What the sections "
      "mean, how a file fails to load and the shipped scenarios: [scenarios.md](scenarios.md).\n"
      "\n"
      "- Types: *number* (finite), *int*, *bool* (`true` or `false`), *[a, b, …]* a list of "
      "that many numbers, `a` | `b` one of those names.\n"
      "- Default: the value a key keeps when it is not given; *required*: it must be given.\n"
      "- Range: checked when the key is read; [a, b] is closed, (a, b) open; for a list of "
      "numbers each element, and *norm* its length. Rules that involve other keys are in the "
      "last column; they are checked once the whole file is read.\n";
  return schema::Markdown(DescribeScenarioSchema(), preamble);
}

}  // namespace shoal
