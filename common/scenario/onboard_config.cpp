// SPDX-License-Identifier: Apache-2.0
#include "scenario/onboard_config.hpp"

#include <algorithm>

namespace shoal {
namespace {

/// The model the drone's law and its own-state prediction assume: surge,
/// sway and yaw inertia, damping and thrust limits of the 3-DOF vehicle or,
/// in 6-DOF, of the BlueROV2 (its thrusters' capacity), with its heave law.
void UseOwnModel(const Scenario& s, OnboardConfig& c) {
  c.mass_diag = s.vehicle.mass_diag;
  c.own_model.mass_diag = s.vehicle.mass_diag;
  c.own_model.damping_linear = s.vehicle.damping_diag;
  c.own_model.damping_quadratic.setZero();
  c.own_model.tau_max = s.vehicle.tau_max;
  if (!s.six_dof()) return;
  // The horizontal law sees the 6-DOF vehicle's surge, sway and yaw
  // inertia (rigid body plus added mass); heave has its own law.
  const Bluerov2Model model(s.vehicle6);
  const Matrix6d& m = model.MassMatrix();
  c.mass_diag = Vector3d(m(0, 0), m(1, 1), m(5, 5));
  // The own-state prediction: surge, sway and yaw of the 6-DOF model, its
  // quadratic damping too, and what the eight thrusters give on each axis.
  const Vector6d& dl = s.vehicle6.linear_damping;
  const Vector6d& dq = s.vehicle6.quadratic_damping;
  const Vector6d cap = ThrusterAllocation(s.vehicle6).Capacity();
  c.own_model.mass_diag = c.mass_diag;
  c.own_model.damping_linear = Vector3d(dl[0], dl[1], dl[5]);
  c.own_model.damping_quadratic = Vector3d(dq[0], dq[1], dq[5]);
  c.own_model.tau_max = Vector3d(cap[0], cap[1], cap[5]);
  c.heave.enabled = true;
  c.heave.mass_z = m(2, 2);
  c.heave.net_weight_n = s.vehicle6.weight - s.vehicle6.buoyancy;
  c.heave.q_z = s.controller.heave_q[0];
  c.heave.q_w = s.controller.heave_q[1];
  c.heave.depth = s.reference.depth;
}

}  // namespace

OnboardConfig MakeOnboardConfig(const Scenario& s, int id) {
  const VehicleSpec& v = s.Vehicle(id);
  OnboardConfig c;
  c.id = id;
  c.leader = v.leader;
  c.leader_id = s.LeaderId();
  c.successors = s.faults.leader_successors;
  c.senses = s.Senses(id);
  c.senses_reference = s.SensesReference(id);
  for (const VehicleSpec& o : s.vehicles) c.formation.push_back({o.id, o.offset, o.depth_offset});
  c.schedule = s.schedule;
  c.controller = s.controller;
  c.collision_avoidance = s.collision_avoidance;
  c.obstacle_avoidance = s.obstacle_avoidance;
  c.obstacle_repulsion = s.obstacle_repulsion;
  c.formation_params = s.formation;
  UseOwnModel(s, c);
  c.control_period_s = s.ControlPeriod();
  c.acoustic_period_s = 1.0 / s.rates.acoustic_hz;
  c.max_observation_age_s = s.onboard.max_observation_age_s;
  c.stale_after_s = s.faults.stale_after_periods * s.ControlPeriod();
  c.predict_neighbours = s.onboard.neighbour_prediction == NeighbourPrediction::kConstantVelocity;
  c.predict_own_state = s.onboard.predict_own_state;
  // The mission plan, for the leader and whoever may succeed it.
  const bool successor =
      std::find(c.successors.begin(), c.successors.end(), id) != c.successors.end();
  if (v.leader || successor) {
    c.waypoints = s.reference.waypoints;
    c.speed_mps = s.reference.speed_mps;
    c.corner_radius_m = s.reference.corner_radius_m;
  }
  return c;
}

}  // namespace shoal
