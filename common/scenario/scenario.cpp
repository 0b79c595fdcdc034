// SPDX-License-Identifier: Apache-2.0
#include "scenario/scenario.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "scenario/scenario_schema.hpp"

// Loading is done in two passes over one tree:
//   1. Read: walk the YAML tree with the schema's tables
//      (scenario_schema.cpp), rejecting unknown/duplicate keys, values of the
//      wrong type or shape and values out of their key's range, and fill the
//      Scenario. Every field read is recorded with its source line under its
//      field path.
//   2. Validate: check the rules that involve more than one key on the filled
//      Scenario (below), reporting each failure at the line recorded for its
//      field path (or for the nearest enclosing field when the value is a
//      default).
//
// Messages read "<origin>:<line>: <field path>: <what is wrong>"
// (scenario/yaml_reader.hpp).

namespace shoal {
namespace {

using schema::FormatIds;
using schema::FormatNumber;
using schema::FormatVector;
using schema::Index;
using schema::Reader;

// ------------------------------------------------------------------ validate

void ValidateRates(const Reader& r, const RatesSpec& rt) {
  if (rt.camera_hz > rt.control_hz) {
    r.Fail("rates.camera_hz", FormatNumber(rt.camera_hz) + " Hz exceeds control_hz " +
                                  FormatNumber(rt.control_hz) + " Hz");
  }
  // The plant advances a whole number of RK4 steps per control period.
  const double period = 1.0 / rt.control_hz;
  const double ratio = period / rt.integration_step_s;
  const double n = std::round(ratio);
  if (n < 1.0 || std::abs(n * rt.integration_step_s - period) > 1e-9 * period) {
    r.Fail("rates.integration_step_s",
           FormatNumber(rt.integration_step_s) + " s does not divide the control period " +
               FormatNumber(period) + " s (ratio " + FormatNumber(ratio) + ")");
  }
}

/// The sections that belong to one model only.
void ValidateModel(const Reader& r, const Scenario& s) {
  if (!s.six_dof() && r.Has("attitude")) {
    r.Fail("attitude", "roll and pitch exist only in model " + std::string(kModelBlueRov2));
  }
  if (s.six_dof() && r.Has("vehicle")) {
    r.Fail("vehicle", "mass, damping and tau_max describe " + std::string(kModelBlueRov1) + "; " +
                          std::string(kModelBlueRov2) + " has its published parameters");
  }
}

/// Depths: only a 6-DOF model has them; changes in order, within the run;
/// the reference plus an offset stays within [0, 100] m.
void ValidateDepth(const Reader& r, const Scenario& s) {
  auto depth = [&](double z, const std::string& path) {
    if (!s.six_dof() && z != 0.0) {
      r.Fail(path, "a depth needs model " + std::string(kModelBlueRov2) + " (the 3-DOF model " +
                       std::string(kModelBlueRov1) + " stays in the horizontal plane)");
    }
  };
  for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
    depth(s.vehicles[k].initial_depth, Index("vehicles", k) + ".initial_depth");
    depth(s.vehicles[k].depth_offset, Index("vehicles", k) + ".offset[2]");
  }
  depth(s.reference.depth.initial_m, "reference.depth_m");
  double free_from = 0.0;
  for (std::size_t k = 0; k < s.reference.depth.changes.size(); ++k) {
    const DepthChange& d = s.reference.depth.changes[k];
    const std::string p = Index("reference.depth_changes", k);
    if (!s.six_dof()) r.Fail(p, "a depth change needs model " + std::string(kModelBlueRov2));
    schema::CheckNumber(r, p + ".at_s", schema::Closed(free_from, s.duration_s), d.at_s);
    free_from = d.at_s + d.duration_s;
  }
  double lo = s.reference.depth.initial_m, hi = lo;
  for (const DepthChange& d : s.reference.depth.changes) {
    lo = std::min(lo, d.to_m);
    hi = std::max(hi, d.to_m);
  }
  for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
    const double dz = s.vehicles[k].depth_offset;
    if (lo + dz < 0.0) {
      r.Fail(Index("vehicles", k) + ".offset[2]",
             "puts the vehicle above the surface (reference depth " + FormatNumber(lo) +
                 " m + offset " + FormatNumber(dz) + " m)");
    }
    if (hi + dz > kMaxDepthM) {
      r.Fail(Index("vehicles", k) + ".offset[2]",
             "puts the vehicle below " + FormatNumber(kMaxDepthM) + " m (reference depth " +
                 FormatNumber(hi) + " m + offset " + FormatNumber(dz) + " m)");
    }
  }
}

/// At least one vehicle, unique ids, exactly one leader.
void ValidateVehicles(const Reader& r, const Scenario& s) {
  if (s.vehicles.empty()) r.Fail("vehicles", "the list is empty; at least one vehicle is needed");
  std::map<int, std::size_t> index_of;
  int leaders = 0;
  std::size_t first_leader = 0;
  for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
    const VehicleSpec& v = s.vehicles[k];
    const std::string p = Index("vehicles", k);
    const auto [it, fresh] = index_of.emplace(v.id, k);
    if (!fresh) {
      const std::string first = Index("vehicles", it->second);
      r.Fail(p + ".id", "duplicate id " + std::to_string(v.id) + " (also " + first + ", line " +
                            std::to_string(r.LineFor(first)) + ")");
    }
    if (v.leader) {
      if (leaders == 0) first_leader = k;
      if (++leaders > 1) {
        r.Fail(p + ".leader", "more than one leader: vehicles " +
                                  std::to_string(s.vehicles[first_leader].id) + " and " +
                                  std::to_string(v.id) + "; exactly one must have leader: true");
      }
    }
  }
  if (leaders == 0) r.Fail("vehicles", "no vehicle has leader: true; exactly one must");
}

/// graph.reference is the leader; graph.senses names known vehicles, none
/// itself, none twice.
void ValidateGraphIds(const Reader& r, const Scenario& s, const std::set<int>& ids) {
  const int leader = s.LeaderId();
  for (std::size_t k = 0; k < s.graph.reference.size(); ++k) {
    const int id = s.graph.reference[k];
    if (!ids.count(id)) {
      r.Fail(Index("graph.reference", k), "unknown vehicle id " + std::to_string(id));
    }
  }
  if (s.graph.reference != std::vector<int>{leader}) {
    r.Fail("graph.reference", "must be exactly [" + std::to_string(leader) +
                                  "] (the leader; only it senses the reference), got " +
                                  FormatIds(s.graph.reference));
  }
  for (const auto& [i, js] : s.graph.senses) {
    const std::string p = "graph.senses." + std::to_string(i);
    if (!ids.count(i)) r.Fail(p, "unknown vehicle id " + std::to_string(i));
    std::set<int> seen;
    for (std::size_t k = 0; k < js.size(); ++k) {
      const std::string pk = Index(p, k);
      if (!ids.count(js[k])) r.Fail(pk, "unknown vehicle id " + std::to_string(js[k]));
      if (js[k] == i) r.Fail(pk, "vehicle " + std::to_string(i) + " cannot sense itself");
      if (!seen.insert(js[k]).second)
        r.Fail(pk, "vehicle " + std::to_string(js[k]) + " listed twice");
    }
  }
}

/// The vehicles that reach graph.reference. Information flows j -> i when i
/// senses j: a vehicle reaches the reference if it senses it directly or
/// senses a vehicle that does (fixed point).
std::set<int> ReachingReference(const GraphSpec& g) {
  std::set<int> reached(g.reference.begin(), g.reference.end());
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& [i, js] : g.senses) {
      if (reached.count(i)) continue;
      if (std::any_of(js.begin(), js.end(), [&](int j) { return reached.count(j) != 0; })) {
        reached.insert(i);
        grew = true;
      }
    }
  }
  return reached;
}

/// Fails naming the cut-off vehicles, what each of them senses (none reaches
/// the reference), and the missing link: the cut-off vehicle and reached
/// vehicle whose offsets are nearest.
[[noreturn]] void FailCutOff(const Reader& r, const Scenario& s, const std::vector<int>& cut_off,
                             const std::set<int>& reached) {
  const bool one = cut_off.size() == 1;
  std::string senses;
  for (int i : cut_off) {
    senses += (senses.empty() ? "" : ", ") + std::to_string(i) + ": " + FormatIds(s.Senses(i));
  }
  int from = cut_off.front(), to = s.graph.reference.front();
  double best = std::numeric_limits<double>::infinity();
  for (int i : cut_off) {
    for (int j : reached) {
      const double d = (s.Vehicle(i).offset - s.Vehicle(j).offset).norm();
      if (d < best) {
        best = d;
        from = i;
        to = j;
      }
    }
  }
  std::vector<int> fixed = s.Senses(from);
  fixed.push_back(to);
  r.Fail("graph", std::string(one ? "vehicle " : "vehicles ") + FormatIds(cut_off) +
                      " cannot reach the reference: no chain of graph.senses leads from " +
                      (one ? "it" : "them") + " to a vehicle in graph.reference " +
                      FormatIds(s.graph.reference) +
                      " (i senses j carries j's information to i); " +
                      (one ? "it senses " : "they sense ") + senses +
                      "; the missing link: e.g. graph.senses." + std::to_string(from) + ": " +
                      FormatIds(fixed) + " (" + std::to_string(to) +
                      ", which reaches the reference, has the nearest slot)");
}

void ValidateGraph(const Reader& r, const Scenario& s) {
  std::set<int> ids;
  for (const VehicleSpec& v : s.vehicles) ids.insert(v.id);
  ValidateGraphIds(r, s, ids);
  const std::set<int> reached = ReachingReference(s.graph);
  std::vector<int> cut_off;
  for (const VehicleSpec& v : s.vehicles) {
    if (!reached.count(v.id)) cut_off.push_back(v.id);
  }
  if (!cut_off.empty()) FailCutOff(r, s, cut_off, reached);
}

void ValidateFaults(const Reader& r, const Scenario& s) {
  const FaultSpec& f = s.faults;
  std::set<int> ids, seen;
  for (const VehicleSpec& v : s.vehicles) ids.insert(v.id);
  const int leader = s.LeaderId();
  for (std::size_t k = 0; k < f.leader_successors.size(); ++k) {
    const int id = f.leader_successors[k];
    const std::string pk = Index("faults.leader_successors", k);
    if (!ids.count(id)) r.Fail(pk, "unknown vehicle id " + std::to_string(id));
    if (id == leader) r.Fail(pk, "vehicle " + std::to_string(id) + " is the leader itself");
    if (!seen.insert(id).second) r.Fail(pk, "vehicle " + std::to_string(id) + " listed twice");
  }
}

void ValidateReference(const Reader& r, const ReferenceSpec& ref) {
  if (ref.waypoints.size() < 2) {
    r.Fail("reference.waypoints",
           "needs at least 2 waypoints, got " + std::to_string(ref.waypoints.size()));
  }
  for (std::size_t k = 1; k < ref.waypoints.size(); ++k) {
    if ((ref.waypoints[k] - ref.waypoints[k - 1]).norm() < 1e-9) {
      r.Fail(Index("reference.waypoints", k),
             FormatVector(ref.waypoints[k]) + " repeats the previous waypoint");
    }
  }
}

void ValidateController(const Reader& r, const ControllerParams& p) {
  if (p.c_min > p.c_max) {
    r.Fail("controller.c_min", FormatNumber(p.c_min) + " exceeds c_max " + FormatNumber(p.c_max));
  }
  schema::CheckNumber(r, "controller.c0", schema::Closed(p.c_min, p.c_max), p.c0);
}

void ValidateGeometry(const Reader& r, const Scenario& s) {
  const CollisionAvoidanceParams& ca = s.collision_avoidance;
  if (ca.d_in >= ca.d_out) {
    r.Fail("collision_avoidance.d_in", "must be less than d_out, got d_in " +
                                           FormatNumber(ca.d_in) + " >= d_out " +
                                           FormatNumber(ca.d_out));
  }
  for (std::size_t k = 0; k < s.passages.size(); ++k) {
    const PassageSpec& ps = s.passages[k];
    const std::string p = Index("passages", k);
    if ((ps.end - ps.start).norm() < 1e-9) {
      r.Fail(p + ".end", FormatVector(ps.end) + " coincides with start " + FormatVector(ps.start));
    }
    if (ps.width <= ps.delta) {
      r.Fail(p + ".width", "must exceed delta, got width " + FormatNumber(ps.width) + " <= delta " +
                               FormatNumber(ps.delta));
    }
  }
}

/// Runs params.Validate() and turns its std::invalid_argument into a
/// ScenarioError at `section`.
template <typename Params>
void CheckOwnRules(const Reader& r, const std::string& section, const Params& params) {
  try {
    params.Validate();
  } catch (const std::invalid_argument& e) {
    r.Fail(section, e.what());
  }
}

void ValidateChannel(const Reader& r, const Scenario& s) {
  // The channel's own rules; its messages already name the field
  // (channel.camera.loss: ...), reported at the field's line when it has one.
  auto check = [&r](const std::string& section, auto&& validate) {
    try {
      validate(section);
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      const auto colon = what.find(':');
      const std::string field = colon == std::string::npos ? section : what.substr(0, colon);
      r.Fail(field, what.substr(colon == std::string::npos ? 0 : colon + 2));
    }
  };
  check("channel.camera", [&](const std::string& w) { s.channel.camera.Validate(w); });
  check("channel.own_state", [&](const std::string& w) { s.channel.own_state.Validate(w); });
  check("channel.acoustic", [&](const std::string& w) { s.channel.acoustic.Validate(w); });
  if (s.channel.camera.rate_hz != 0.0) r.Fail("channel.camera", "its rate is rates.camera_hz");
}

/// The rules that involve more than one key, once the whole file is read
/// (each key's own range was checked as it was read).
void Validate(const Reader& r, const Scenario& s) {
  ValidateRates(r, s.rates);
  ValidateDepth(r, s);
  ValidateModel(r, s);
  ValidateVehicles(r, s);
  ValidateGraph(r, s);
  ValidateFaults(r, s);
  ValidateReference(r, s.reference);
  ValidateController(r, s.controller);
  ValidateGeometry(r, s);

  // The parameter structs' own rules (common/control, common/model,
  // common/channel). The schema covers them with a line per field; these
  // catch any rule added there later, reported at the section.
  CheckOwnRules(r, "vehicle", s.vehicle);
  CheckOwnRules(r, "controller", s.controller);
  CheckOwnRules(r, "collision_avoidance", s.collision_avoidance);
  CheckOwnRules(r, "obstacle_avoidance", s.obstacle_avoidance);
  CheckOwnRules(r, "obstacle_repulsion", s.obstacle_repulsion);
  CheckOwnRules(r, "formation", s.formation);
  ValidateChannel(r, s);
}

// ----------------------------------------------------------------- formation

/// Heading of the reference's first leg (rad, NED): where a shape points by default.
double FirstLegHeading(const ReferenceSpec& ref) {
  const Vector2d d = ref.waypoints[1] - ref.waypoints[0];
  return std::atan2(d.y(), d.x());
}

/// A shape's own rules, at its path; fills in the default heading.
void CheckShape(const Reader& r, const std::string& path, ShapeSpec& shape,
                const ReferenceSpec& ref) {
  if (std::isnan(shape.heading_rad)) shape.heading_rad = FirstLegHeading(ref);
  if (!std::isfinite(shape.heading_rad)) r.Fail(path + ".heading_deg", "must be finite");
  try {
    shape.Validate();
  } catch (const std::invalid_argument& e) {
    r.Fail(path, e.what());
  }
}

/// Sets the vehicles' offsets from formation.shape (the leader in slot 0,
/// the others in listed order).
void ApplyShape(const Reader& r, Scenario& s) {
  FormationShapeSpec& fs = s.formation_shape;
  CheckShape(r, "formation.shape", fs.shape, s.reference);
  for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
    const std::string p = Index("vehicles", k) + ".offset";
    if (r.Has(p)) {
      r.Fail(p, "formation.shape (line " + std::to_string(r.LineFor("formation.shape")) +
                    ") sets every offset; give one or the other");
    }
  }
  const std::vector<Vector2d> slots = ShapeSlots(fs.shape, static_cast<int>(s.vehicles.size()));
  int next = 1;
  for (VehicleSpec& v : s.vehicles) v.offset = v.leader ? slots[0] : slots[next++];
}

/// Sets the offsets from formation.shape and builds δ(t) from
/// formation.changes. Runs after Validate, so the vehicles, the leader and
/// the reference are sound.
void BuildFormation(const Reader& r, Scenario& s) {
  FormationShapeSpec& fs = s.formation_shape;
  const int n = static_cast<int>(s.vehicles.size());
  if (fs.has_shape) ApplyShape(r, s);
  std::vector<Vector2d> current;
  for (const VehicleSpec& v : s.vehicles) current.push_back(v.offset);
  std::vector<FormationStage> stages;
  double free_from = 0.0;
  for (std::size_t k = 0; k < fs.changes.size(); ++k) {
    FormationChangeSpec& ch = fs.changes[k];
    const std::string p = Index("formation.changes", k);
    schema::CheckNumber(r, p + ".at_s", schema::Closed(free_from, s.duration_s), ch.at_s);
    CheckShape(r, p + ".shape", ch.shape, s.reference);
    const std::vector<Vector2d> slots = ShapeSlots(ch.shape, n);
    const std::vector<int> take = AssignSlots(current, slots);
    FormationStage st;
    st.at_s = ch.at_s;
    st.duration_s = ch.duration_s;
    for (int v = 0; v < n; ++v) st.offsets.push_back(slots[static_cast<std::size_t>(take[v])]);
    current = st.offsets;
    stages.push_back(std::move(st));
    free_from = ch.at_s + ch.duration_s;
  }
  std::vector<Vector2d> initial;
  for (const VehicleSpec& v : s.vehicles) initial.push_back(v.offset);
  s.schedule = FormationSchedule(std::move(initial), std::move(stages));
}

/// The disturbance section drives the plant's eq. 33 terms and current.
void ApplyDisturbance(Scenario& s) {
  s.vehicle.unmodelled_dynamics = s.disturbance.paper_eq33;
  s.vehicle.disturbance = s.disturbance.paper_eq33;
  s.vehicle.current_ned = s.disturbance.current;
  s.vehicle6.current_ned = Vector3d(s.disturbance.current.x(), s.disturbance.current.y(), 0.0);
}

}  // namespace

// ------------------------------------------------------------------- loading

Scenario ParseScenario(const std::string& yaml_text, const std::string& origin) {
  Reader r(origin);
  Scenario s;
  r.ReadDocument(yaml_text,
                 [&](const schema::Node& root) { ScenarioSchema().Read(r, root, "", s); });
  ApplyDisturbance(s);
  Validate(r, s);
  BuildFormation(r, s);
  s.source = origin;
  return s;
}

Scenario LoadScenario(const std::string& path) {
  std::error_code fs_error;
  if (std::filesystem::is_directory(path, fs_error)) {
    throw ScenarioError(path + ": cannot read the scenario file: it is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw ScenarioError(path +
                        ": cannot open the scenario file: " + std::generic_category().message(err));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": cannot read the scenario file");
  return ParseScenario(text.str(), path);
}

}  // namespace shoal
