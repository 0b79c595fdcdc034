// SPDX-License-Identifier: Apache-2.0
// The scenario schema, continued: the control law's sections (controller,
// collision_avoidance, obstacle_avoidance, obstacle_repulsion, formation).
// See scenario_schema.cpp.

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "scenario/scenario_schema.hpp"

namespace shoal {

using schema::Closed;
using schema::Interval;
using schema::Node;
using schema::NonNegative;
using schema::Positive;
using schema::Range;
using schema::Reader;
using schema::Section;

namespace {

/// heading_deg, held in radians; not given: NaN, which the loader turns into
/// the heading of the reference's first leg.
schema::Entry<ShapeSpec> HeadingEntry() {
  auto e = schema::Fields<ShapeSpec>::Make("heading_deg", "number", "", "deg",
                                           "where the front points, clockwise from north");
  e.read = [](Reader& r, const Node& n, const std::string& p, ShapeSpec& s) {
    s.heading_rad = r.Number(n, p) * std::numbers::pi / 180.0;
  };
  e.show = [](const ShapeSpec&) { return std::string("along the reference's first leg"); };
  return e;
}

const Section<ShapeSpec>& Shape() {
  using F = schema::Fields<ShapeSpec>;
  static const Section<ShapeSpec> table(
      "A formation shape (see beyond-the-paper.md, \"Formation shapes and shape changes\"); the "
      "leader takes slot 0, the others follow in the order of `vehicles`.",
      {F::Choice("kind", &ShapeSpec::kind,
                 std::vector<std::pair<std::string_view, ShapeKind>>{
                     {"line_abreast", ShapeKind::kLineAbreast},
                     {"column", ShapeKind::kColumn},
                     {"wedge", ShapeKind::kWedge},
                     {"diamond", ShapeKind::kDiamond},
                     {"circle", ShapeKind::kCircle},
                     {"grid", ShapeKind::kGrid},
                     {"v", ShapeKind::kWedge}},
                 "`v` is the wedge")
           .Required(),
       F::Number("spacing", &ShapeSpec::spacing_m, Positive(), "m",
                 "the distance between neighbouring slots"),
       F::Number("angle_deg", &ShapeSpec::wedge_angle_deg, Interval(0.0, 180.0, true, true), "deg",
                 "a wedge's full opening"),
       F::Integer("columns", &ShapeSpec::columns, NonNegative(), "", "a grid's columns; 0: ⌈√n⌉"),
       HeadingEntry()});
  return table;
}

/// A key holding a shape: read by Shape() with heading_rad NaN until
/// heading_deg is read; `given` marks the struct (may be empty).
template <typename T, typename Acc>
schema::Entry<T> ShapeEntry(std::string key, Acc acc, std::function<void(T&)> given,
                            std::string doc) {
  auto e = schema::Fields<T>::Make(std::move(key), "mapping", "", "", std::move(doc));
  e.read = [acc, given](Reader& r, const Node& n, const std::string& p, T& t) {
    if (given) given(t);
    ShapeSpec& shape = std::invoke(acc, t);
    shape.heading_rad = std::nan("");
    Shape().Read(r, n, p, shape);
  };
  e.check = [acc](const Reader& r, const std::string& p, const T& t) {
    Shape().CheckDefaults(r, p, std::invoke(acc, t));
  };
  e.child = [acc](const T& t, const std::string& p) {
    return Shape().Describe(std::invoke(acc, t), p);
  };
  return e;
}

const Section<FormationChangeSpec>& FormationChanges() {
  using F = schema::Fields<FormationChangeSpec>;
  static const Section<FormationChangeSpec> table(
      "One change of the formation's shape (eq. 29): the offsets blend smoothly into the new "
      "shape, each vehicle taking the slot that minimises the squared distances moved.",
      {F::Number("at_s", &FormationChangeSpec::at_s, Range(), "s",
                 "start, run time; within [end of the previous change, the run's `duration_s`]")
           .Required(),
       F::Number("duration_s", &FormationChangeSpec::duration_s, NonNegative(), "s",
                 "length of the blend"),
       ShapeEntry<FormationChangeSpec>("shape", &FormationChangeSpec::shape, {}, "the new shape")
           .Required()});
  return table;
}

}  // namespace

const Section<ControllerParams>& ControllerSchema() {
  using F = schema::Fields<ControllerParams>;
  using C = ControllerParams;
  static const Section<ControllerParams> table(
      "The DANNC gains (paper section 3; the defaults are the paper's where it gives them; why "
      "several differ from a literal reading: paper.md, \"Readings\").",
      {F::Vector<6>("q_diag", &C::q_diag, "6 numbers", Positive(), "",
                    "Q of the Riccati equation (eq. 15)"),
       F::Integer(
           "neurons", [](auto& c) -> auto& { return c.basis.neurons; }, Closed(1, kMaxNeurons), "",
           "RBF neurons s (eq. 17)"),
       F::Choice(
           "basis", [](auto& c) -> auto& { return c.basis.kind; },
           std::vector<std::pair<std::string_view, BasisKind>>{
               {"gaussian", BasisKind::kGaussian}, {"log-sigmoid", BasisKind::kLogSigmoid}},
           "the network's basis functions"),
       F::Number(
           "width", [](auto& c) -> auto& { return c.basis.width; }, Positive(), "",
           "the Gaussian width b, in normalised units"),
       F::Number(
           "kappa", [](auto& c) -> auto& { return c.basis.kappa; }, Positive(), "",
           "the log-sigmoid slope κ"),
       F::Vector<6>(
           "input_scale", [](auto& c) -> auto& { return c.basis.input_scale; }, "6 numbers",
           Positive(), "m, m, rad, m/s, m/s, rad/s",
           "normalisation of the network inputs (e_x, e_y, e_ψ, u, v, r)"),
       F::Number("gamma_c", &C::gamma_c, NonNegative(), "",
                 "coupling adaptation rate Γ_c (eq. 14)"),
       F::Number("c0", &C::c0, Range(), "",
                 "initial coupling weight c_i(0); in [`c_min`, `c_max`]"),
       F::Number("c_min", &C::c_min, Positive(), "", "lower bound of c_i; at most `c_max`"),
       F::Number("c_max", &C::c_max, Range(), "", "upper bound of c_i"),
       F::Number("gamma_w", &C::gamma_w, NonNegative(), "", "weight adaptation rate Γ_W (eq. 18)"),
       F::VectorOrNumber<3>("w_bound", &C::w_bound, Positive(), "",
                            "projection bound θ_M per output axis (surge, sway, yaw)"),
       F::Number("w_epsilon", &C::w_epsilon, Interval(0.0, 1.0, true, false), "",
                 "projection tolerance ε_θ (eq. 21), a fraction of the bound"),
       F::Number("gamma_s", &C::gamma_s, NonNegative(), "", "Γ_S (eq. 24)"),
       F::Number("s_max", &C::s_max, NonNegative(), "", "bound on S_i"),
       F::Number("robust_floor", &C::robust_floor, Interval(0.0, 1.0, true, false), "",
                 "the floor on e^{−t} in eq. 23"),
       F::Vector<2>("heave_q", &C::heave_q, "2 numbers", Positive(), "",
                    "Q of the vertical Riccati design (6-DOF depth law)")});
  return table;
}

const Section<CollisionAvoidanceParams>& CollisionAvoidanceSchema() {
  using F = schema::Fields<CollisionAvoidanceParams>;
  using C = CollisionAvoidanceParams;
  static const Section<CollisionAvoidanceParams> table(
      "The repulsive potential between vehicles (eq. 26–27).",
      {F::Flag("enabled", &C::enabled, "the collision avoidance term u_ca"),
       F::Number("d_in", &C::d_in, Positive(), "m",
                 "no pair should come closer; less than `d_out`"),
       F::Number("d_out", &C::d_out, Range(), "m", "D_out: the potential acts inside it"),
       F::Number("sigma", &C::sigma, Positive(), "m²", "σ_ij"),
       F::Number("gain", &C::gain, NonNegative(), "N", "gain on eq. 27 (paper.md, \"Readings\")")});
  return table;
}

const Section<ObstacleAvoidanceParams>& ObstacleAvoidanceSchema() {
  using F = schema::Fields<ObstacleAvoidanceParams>;
  using O = ObstacleAvoidanceParams;
  static const Section<ObstacleAvoidanceParams> table(
      "The Bézier detour of the reference around an obstacle (Algorithm 1).",
      {F::Flag("enabled", &O::enabled, "plan detours"),
       F::Number("r_in", &O::r_in, Positive(), "m",
                 "plan a detour when an obstacle is this close to the leader"),
       F::Number("clearance", &O::clearance, NonNegative(), "m",
                 "wanted distance from every formation slot to the obstacle surface"),
       F::Number("ramp_length", &O::ramp_length, Positive(), "m",
                 "along-track length of each Bézier ramp"),
       F::Number("max_shift", &O::max_shift, Interval(0.0, 30.0, true, false), "m",
                 "largest lateral shift of the reference")});
  return table;
}

const Section<ObstacleRepulsionParams>& ObstacleRepulsionSchema() {
  using F = schema::Fields<ObstacleRepulsionParams>;
  using O = ObstacleRepulsionParams;
  static const Section<ObstacleRepulsionParams> table(
      "Each drone's own repulsion from the obstacles its sonar reports (beyond the paper).",
      {F::Flag("enabled", &O::enabled, "off in the paper's scenarios"),
       F::Number("clearance", &O::clearance, NonNegative(), "m",
                 "no drone comes closer to an obstacle surface"),
       F::Number("band", &O::band, Positive(), "m", "the force acts from clearance + band inward"),
       F::Number("gain", &O::gain, NonNegative(), "N", "the force at the middle of the band"),
       F::Number("damping", &O::damping, NonNegative(), "N·s/m",
                 "on the speed of approach inside the band")});
  return table;
}

/// formation: FormationParams and the shape of the formation.
const Section<Scenario>& FormationSchema() {
  using F = schema::Fields<Scenario>;
  static const Section<Scenario> table(
      "The time-varying formation and how it passes narrow areas (eq. 29–30).",
      {F::Number(
           "scale_rate", [](auto& s) -> auto& { return s.formation.scale_rate; }, Positive(), "1/s",
           "largest rate of change of the formation scale"),
       F::Number(
           "passage_lookahead", [](auto& s) -> auto& { return s.formation.passage_lookahead; },
           NonNegative(), "m", "the leader starts shrinking when an entrance is this far ahead"),
       F::Number(
           "passage_exit_margin", [](auto& s) -> auto& { return s.formation.passage_exit_margin; },
           NonNegative(), "m", "restored this far past the exit, beyond the formation's length"),
       F::Number(
           "passage_memory_s", [](auto& s) -> auto& { return s.formation.passage_memory_s; },
           NonNegative(), "s",
           "the shrink decision is held this long after the passage was last sensed"),
       F::Choice(
           "passage_fit", [](auto& s) -> auto& { return s.formation.passage_fit; },
           std::vector<std::pair<std::string_view, FormationParams::PassageFit>>{
               {"pairwise", FormationParams::PassageFit::kPairwise},
               {"lateral", FormationParams::PassageFit::kLateral}},
           "eq. 30 as printed, or only the extent across the passage axis"),
       ShapeEntry<Scenario>(
           "shape", [](auto& s) -> auto& { return s.formation_shape.shape; },
           [](Scenario& s) { s.formation_shape.has_shape = true; },
           "sets every vehicle's offset; not with `vehicles[].offset`"),
       F::ListOf(
           "changes", [](auto& s) -> auto& { return s.formation_shape.changes; },
           FormationChanges(), "in order of `at_s`")});
  return table;
}

}  // namespace shoal
