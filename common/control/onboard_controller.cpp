// SPDX-License-Identifier: Apache-2.0
#include "control/onboard_controller.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "control/leadership.hpp"

namespace shoal {
namespace {

/// Sonar contacts faster than this (NED, m/s) are moving obstacles.
constexpr double kMovingObstacleMps = 0.05;
/// A sonar hull this close to a vehicle in view (m) is that vehicle: about
/// twice the BlueROV's length, well above the camera's and sonar's errors
/// and well below any spacing a formation keeps.
constexpr double kSameVehicleM = 1.0;

}  // namespace

void OnboardConfig::Validate() const {
  auto fail = [this](const std::string& what) {
    std::ostringstream m;
    m << "drone " << id << ": " << what;
    throw std::invalid_argument(m.str());
  };
  controller.Validate();
  collision_avoidance.Validate();
  obstacle_avoidance.Validate();
  obstacle_repulsion.Validate();
  formation_params.Validate();
  if (!(control_period_s > 0.0) || !std::isfinite(control_period_s))
    fail("control period must be positive");
  if (!(acoustic_period_s > 0.0) || !std::isfinite(acoustic_period_s))
    fail("acoustic period must be positive");
  if (!(max_observation_age_s > 0.0)) fail("max_observation_age_s must be positive");
  if (!(stale_after_s > 0.0)) fail("stale_after_s must be positive");
  if (heave.enabled && (!(heave.mass_z > 0.0) || !std::isfinite(heave.net_weight_n) ||
                        !(heave.q_z > 0.0) || !(heave.q_w > 0.0)))
    fail("heave: mass_z, q_z and q_w must be positive and net_weight_n finite");
  const bool successor = std::find(successors.begin(), successors.end(), id) != successors.end();
  if (successor && leader) fail("the leader cannot be its own successor");
  if (successor && waypoints.size() < 2)
    fail("a leader's successor needs the mission plan (waypoints)");
  if (static_cast<int>(senses.size()) > kMaxNeighbours) fail("senses more than 32 neighbours");
  if (formation.size() > 64) fail("formation larger than 64 vehicles");
  if (schedule.size() != 0 && schedule.size() != static_cast<int>(formation.size()))
    fail("the formation schedule does not cover every member");
  bool self = false;
  for (const FormationMember& f : formation) self = self || f.id == id;
  if (!self) fail("own id missing from the formation");
  for (int j : senses) {
    bool known = false;
    for (const FormationMember& f : formation) known = known || f.id == j;
    if (!known || j == id) {
      std::ostringstream m;
      m << "senses unknown or own id " << j;
      fail(m.str());
    }
  }
  if (leader && waypoints.size() < 2) fail("the leader needs a mission plan (waypoints)");
  if (senses_reference && !leader) fail("only the leader senses the reference");
}

OnboardController::OnboardController(const OnboardConfig& config)
    : cfg_((config.Validate(), config)),
      ctrl_(config.controller, config.collision_avoidance, config.mass_diag,
            config.obstacle_repulsion),
      own_predictor_(config.own_model),
      scale_(config.formation_params.scale_rate),
      heave_gains_(ComputeHeaveGains(config.heave.mass_z, config.heave.q_z, config.heave.q_w)) {
  if (cfg_.waypoints.size() >= 2)
    path_.emplace(cfg_.waypoints, cfg_.speed_mps, cfg_.corner_radius_m);
  if (cfg_.schedule.size() == 0) {
    std::vector<Vector2d> fixed;
    for (const FormationMember& f : cfg_.formation) fixed.push_back(f.offset);
    cfg_.schedule = FormationSchedule(std::move(fixed), {});
  }
  self_ = MemberIndex(cfg_.id);
  n_graph_ = n_tracks_ = static_cast<int>(cfg_.senses.size());
  for (int k = 0; k < n_tracks_; ++k) {
    tracks_[k].id = cfg_.senses[k];
    tracks_[k].member = MemberIndex(cfg_.senses[k]);
  }
}

void OnboardController::Reset() {
  ctrl_.Reset();
  own_predictor_.Reset();
  scale_ = FormationScale(cfg_.formation_params.scale_rate);
  detour_ = Detour{};
  n_handled_ = 0;
  n_tracks_ = n_graph_;
  for (int k = 0; k < n_tracks_; ++k) tracks_[k].valid = false;
  own_.fill(OwnSample{});
  now_ = OwnSample{};
  last_acoustic_s_ = -1e9;
  scale_command_ = 1.0;
  passage_target_ = 1.0;
  passage_seen_s_ = -1e9;
  has_exit_ = false;
  passage_visible_s_ = -1e9;
  hold_requested_ = holding_ = false;
  hold_path_t_ = path_time_offset_ = 0.0;
  n_lost_ = 0;
}

int OnboardController::MemberIndex(int id) const {
  for (std::size_t k = 0; k < cfg_.formation.size(); ++k)
    if (cfg_.formation[k].id == id) return static_cast<int>(k);
  return -1;
}

void OnboardController::UpdateTracks(const Measurement& m) {
  // Camera observations -> tracks (odometry frame), combined with the own
  // state at the image time.
  for (int k = 0; k < m.n_neighbours && k < kMaxNeighbours; ++k) {
    const NeighbourObservation& o = m.neighbours[k];
    // A non-finite observation is invalid: it never replaces a good track.
    if (!o.p_ij_b.allFinite() || !o.v_ij_b.allFinite() || !std::isfinite(o.psi_ij) ||
        !std::isfinite(o.r_ij) || !std::isfinite(o.stamp_s) || o.stamp_s > m.t_s + 1e-9) {
      continue;
    }
    Track* tr = FindTrack(o.id);
    if (tr == nullptr || (tr->valid && o.stamp_s <= tr->stamp)) continue;
    const OwnSample& at = OwnAt(o.stamp_s);
    const Matrix2d r = Rot2(at.psi);
    tr->valid = true;
    tr->stamp = o.stamp_s;
    tr->q = at.p_odo + r * o.p_ij_b;
    tr->v_n = at.v_n + r * o.v_ij_b;
    tr->psi = WrapAngle(at.psi + o.psi_ij);
    tr->r = at.r + o.r_ij;
    tr->z = at.depth + o.dz;
    tr->z_rate = at.depth_rate + o.dz_rate;
    // The observation as taken, rotated to NED with the heading of then.
    tr->held.p_n = r * o.p_ij_b;
    tr->held.v_n = r * o.v_ij_b;
    tr->held.psi = o.psi_ij;
    tr->held.r = o.r_ij;
  }
}

int OnboardController::SortContacts(const Measurement& m, int& n_rel) {
  // Live vehicles' hulls the sonar reports (the camera does not see them)
  // are kept clear of by eq. 27, unless a vehicle in view already stands
  // there; every other contact is an obstacle.
  int n_obstacles = 0;
  for (int k = 0; k < std::clamp(m.n_obstacles, 0, kMaxObstacles); ++k) {
    const ObstacleObservation& ob = m.obstacles[k];
    if (!ob.hull) {
      obstacles_[n_obstacles++] = ob;
      continue;
    }
    if (!ob.p_io_b.allFinite()) continue;
    bool seen = false;
    for (int r = 0; r < n_rel && !seen; ++r) seen = (rel_b_[r] - ob.p_io_b).norm() < kSameVehicleM;
    if (!seen) rel_b_[n_rel++] = ob.p_io_b;
  }
  return n_obstacles;
}

OnboardController::Track* OnboardController::FindTrack(int id) {
  if (id == cfg_.id) return nullptr;
  for (int t = 0; t < n_tracks_; ++t)
    if (tracks_[t].id == id) return &tracks_[t];
  // A vehicle outside the graph: tracked for avoidance only. When the table
  // is full, the stalest of these gives its place up.
  int slot = n_tracks_;
  if (slot == kMaxNeighbours) {
    slot = -1;
    for (int t = n_graph_; t < n_tracks_; ++t)
      if (slot < 0 || !tracks_[t].valid || tracks_[t].stamp < tracks_[slot].stamp) slot = t;
    if (slot < 0) return nullptr;  // every place is a graph neighbour's
  } else {
    ++n_tracks_;
  }
  Track& tr = tracks_[slot];
  tr = Track{};
  tr.id = id;
  tr.member = MemberIndex(id);
  return &tr;
}

const OnboardController::OwnSample& OnboardController::OwnAt(double t) const {
  // Newest sample at or before t; the history covers the last 256 steps.
  const OwnSample* best = &now_;
  double best_t = -1.0;
  for (const OwnSample& h : own_) {
    if (h.t >= 0.0 && h.t <= t + 1e-9 && h.t > best_t) {
      best_t = h.t;
      best = &h;
    }
  }
  return *best;
}

void OnboardController::UpdateLeaderFormation(const Measurement& m, double psi) {
  // Eq. 30: shrink while the formation is in (or about to enter) a passage.
  // The decision is latched: it holds while the passage was seen within the
  // last passage_memory_s (the sensor loses it while the heading swings, e.g.
  // on a detour) and ends as soon as the whole formation is past the exit.
  // Once the leader is inside, the exit is remembered (from its fix) and the
  // formation stays shrunk until its full-size tail is past it along the
  // passage's axis, even while the sensor reports the next passage ahead; if
  // the leader turns away and no passage is in view for passage_memory_s,
  // the formation grows back then.
  const FormationParams& fp = cfg_.formation_params;
  const PassageObservation& ps = m.passage;
  if (ps.valid && std::isfinite(ps.to_entrance) && std::isfinite(ps.length) &&
      std::isfinite(ps.width) && std::isfinite(ps.delta) && std::isfinite(ps.axis_psi)) {
    // The shape the formation has, or is changing into.
    const std::span<const Vector2d> slots(cfg_.schedule.TargetAt(m.t_s));
    const double capped =
        fp.passage_fit == FormationParams::PassageFit::kLateral
            ? PassageFitScale(slots, WrapAngle(psi + ps.axis_psi), ps.width, ps.delta)
            : PassageScale(slots, ps.width, ps.delta);
    // Length of the formation behind the leader along its heading.
    const Vector2d t_hat(std::cos(psi), std::sin(psi));
    const Vector2d& own = slots[static_cast<std::size_t>(self_)];
    double behind = 0.0;
    for (const Vector2d& slot : slots) behind = std::max(behind, t_hat.dot(own - slot));
    // The formation grows back towards the reference's offsets, so its tail
    // falls back as it grows: restore only once the full-size tail is out.
    const double exit_after = ps.length + behind + fp.passage_exit_margin;
    passage_visible_s_ = m.t_s;
    if (ps.to_entrance <= fp.passage_lookahead && ps.to_entrance >= -exit_after) {
      passage_target_ = has_exit_ ? std::min(passage_target_, capped) : capped;
      passage_seen_s_ = m.t_s;
      if (ps.to_entrance <= 0.0 && m.has_fix && m.eta.allFinite()) {
        const double axis = WrapAngle(psi + ps.axis_psi);
        exit_axis_ = Vector2d(std::cos(axis), std::sin(axis));
        exit_n_ = m.eta.head<2>() + (ps.to_entrance + ps.length) * exit_axis_;
        exit_clear_m_ = behind + fp.passage_exit_margin;
        has_exit_ = true;
      }
    } else if (ps.to_entrance < -exit_after && !has_exit_) {
      passage_target_ = 1.0;
    }
  }
  if (has_exit_ && m.has_fix && m.eta.allFinite()) {
    if (exit_axis_.dot(m.eta.head<2>() - exit_n_) > exit_clear_m_ ||
        m.t_s - passage_visible_s_ > fp.passage_memory_s) {
      has_exit_ = false;
      passage_target_ = 1.0;
    }
  } else if (m.t_s - passage_seen_s_ > fp.passage_memory_s) {
    passage_target_ = 1.0;
  }
  scale_command_ = passage_target_;
  scale_.set_target(passage_target_);
}

bool OnboardController::LeaderReference(const Measurement& m, ReferenceState& ref) {
  // The reference as the plant gives it, unless it was ever held: then this
  // drone's own copy of the path, shifted by the time spent holding.
  if (!path_ && !m.has_reference) return false;
  if (holding_) {
    ref = path_->At(hold_path_t_);
    cfg_.heave.depth.At(hold_path_t_, ref.z, ref.z_rate);
    ref.v_n.setZero();
    ref.r = 0.0;
    ref.z_rate = 0.0;
  } else if (m.has_reference && (path_time_offset_ == 0.0 || !path_)) {
    ref = m.reference;
  } else {
    ref = path_->At(m.t_s - path_time_offset_);
    cfg_.heave.depth.At(m.t_s - path_time_offset_, ref.z, ref.z_rate);
  }
  if (!path_) return true;  // no plan: no detour look-ahead
  // Algorithm 1: an obstacle within r_in of the leader triggers a detour plan
  // (once per obstacle); the detour ends by itself after the obstacle.
  if (cfg_.obstacle_avoidance.enabled && m.has_fix && !detour_.active) {
    for (int k = 0; k < m.n_obstacles; ++k) {
      const ObstacleObservation& ob = m.obstacles[k];
      // A live vehicle's hull is kept clear of by eq. 27, never planned around.
      if (ob.hull || !ob.p_io_b.allFinite() || ob.p_io_b.norm() > cfg_.obstacle_avoidance.r_in)
        continue;
      // A moving obstacle (its NED velocity: own velocity plus the relative
      // one) is no fixed point to plan a path around: the drones' own
      // repulsion keeps clear of it.
      const Vector2d v_o = Rot2(m.eta[2]) * (m.nu.head<2>() + ob.v_io_b);
      if (v_o.norm() > kMovingObstacleMps) continue;
      const Vector2d p_o = m.eta.head<2>() + Rot2(m.eta[2]) * ob.p_io_b;
      bool seen = false;
      for (int h = 0; h < n_handled_; ++h) seen = seen || (handled_[h] - p_o).norm() < 1.0;
      if (seen) continue;
      // Slots relative to the reference: the nominal offsets (scale 1, the
      // conservative choice while a passage may change the scale).
      detour_ = PlanDetour(*path_, ref.s, std::span<const Vector2d>(cfg_.schedule.TargetAt(m.t_s)),
                           p_o, ob.radius, cfg_.obstacle_avoidance);
      if (n_handled_ < kMaxObstacles) handled_[n_handled_++] = p_o;
      if (detour_.active) break;
    }
  }
  if (detour_.active && ref.s >= detour_.s_end) detour_.active = false;
  ref = ApplyDetour(ref, detour_);
  return true;
}

void OnboardController::Step(const Measurement& m, OnboardOutput& out) {
  Compute(m, out);
  own_predictor_.Record(m.t_s, out.tau);
}

void OnboardController::Compute(const Measurement& m, OnboardOutput& out) {
  out = OnboardOutput{};
  out.mode = kModeNominal;
  const bool leads = UpdateLeadership(m, out);  // who leads (succession)
  const OwnNow own = UpdateOwnState(m, out);    // ψ, ν at the control instant
  UpdateTracks(m);                              // camera observations (x_j)
  const FormationTarget target = UpdateFormationTarget(m, leads, own.psi, out);  // eq. 29–30

  // The terms of eq. 12 and the vehicles to keep clear of (eq. 27): the
  // neighbours in view, then the sonar's hulls; without a fresh neighbour
  // the last estimates (hold station); the reference, for the drone that
  // senses it.
  StepLinks links;
  AddNeighbourLinks(m, target.scale, own.psi, links);
  links.n_obstacles = SortContacts(m, links.n_rel);
  out.neighbours_used = links.n;
  out.oldest_observation_age_s = links.oldest_age_s;
  if (!leads && n_graph_ > 0 && links.n == 0) AddHoldStationLinks(m, target.scale, links, out);
  if (leads) UpdateReferenceHold(m, out);
  AddReferenceLink(m, leads, own, links);
  if (detour_.active) out.mode |= kModeDetour;
  out.detour_active = detour_.active;

  if (own.stale) return;                  // zero output, laws frozen
  DanncStep(m, own, target, links, out);  // eq. 28
}

bool OnboardController::UpdateLeadership(const Measurement& m, OnboardOutput& out) {
  // Who leads: the lost roster of the acoustic network decides, the same way
  // on every drone (the leader, else its first live successor).
  n_lost_ = 0;
  for (int k = 0; k < m.n_lost && k < kMaxLost; ++k) lost_[n_lost_++] = m.lost[k];
  out.active_leader =
      ActiveLeader(cfg_.leader_id, cfg_.successors, std::span<const int>(lost_.data(), n_lost_));
  const bool leads = out.active_leader == cfg_.id;
  if (leads && !cfg_.leader) out.mode |= kModeSuccessor;
  return leads;
}

bool OnboardController::IsLost(int id) const {
  const auto end = lost_.begin() + n_lost_;
  return std::find(lost_.begin(), end, id) != end;
}

OnboardController::OwnNow OnboardController::UpdateOwnState(const Measurement& m,
                                                            OnboardOutput& out) {
  // Own state older than the stale limit: no command can be trusted. Zero
  // thrust and every adaptive law frozen until fresh data returns; camera
  // observations and acoustic messages are still taken in, and the stale
  // own sample is not recorded (dead reckoning spans the gap with the last
  // fresh velocity).
  OwnNow own;
  out.own_age_s = m.t_s - m.own_stamp_s;
  own.stale = !std::isfinite(out.own_age_s) || out.own_age_s > cfg_.stale_after_s + 1e-9;
  if (own.stale) out.mode |= kModeStale;

  // Own heading and velocity at the control instant: the sample as
  // delivered, or predicted forward over its age with the commands sent
  // since (own-state delay compensation).
  own.psi = m.psi;
  own.nu = m.nu;
  // Sensor clocks tick in nanoseconds: an age under a microsecond is a
  // fresh sample (nothing to predict, and the same bits in every process).
  if (cfg_.predict_own_state && !own.stale && out.own_age_s > 1e-6) {
    out.own_predicted = own_predictor_.Predict(m.own_stamp_s, m.psi, m.nu, m.t_s, own.psi, own.nu);
  }

  // Own state: dead-reckon with the previous step's velocity, then record.
  if (!own.stale && std::isfinite(m.t_s) && std::isfinite(own.psi) && own.nu.allFinite()) {
    if (now_.t >= 0.0) now_.p_odo += (m.t_s - now_.t) * now_.v_n;
    now_.t = m.t_s;
    now_.psi = own.psi;
    now_.v_n = Rot2(own.psi) * own.nu.head<2>();
    now_.r = own.nu[2];
    now_.depth = m.depth;
    now_.depth_rate = m.depth_rate;
    own_[own_head_] = now_;
    own_head_ = (own_head_ + 1) % kOwnHistory;
  }
  return own;
}

OnboardController::FormationTarget OnboardController::UpdateFormationTarget(const Measurement& m,
                                                                            bool leads, double psi,
                                                                            OnboardOutput& out) {
  // Formation scale: whoever leads decides (eq. 30) and broadcasts; the
  // others follow the latest acoustic command of the one leading.
  if (leads) {
    UpdateLeaderFormation(m, psi);
    if (m.t_s - last_acoustic_s_ >= cfg_.acoustic_period_s - 1e-9) {
      last_acoustic_s_ = m.t_s;
      out.send_acoustic = true;
      out.acoustic = AcousticMessage{cfg_.id, m.t_s, scale_command_};
    }
  } else {
    for (int k = 0; k < m.n_acoustic && k < kMaxAcoustic; ++k) {
      const AcousticMessage& a = m.acoustic[k];
      if (a.from == out.active_leader && std::isfinite(a.formation_scale) &&
          a.formation_scale > 0.0)
        scale_.set_target(a.formation_scale);
    }
  }
  scale_.Update(cfg_.control_period_s);
  FormationTarget f;
  f.scale = scale_.value();
  out.formation_scale = f.scale;
  if (f.scale < 1.0 - 1e-9) out.mode |= kModeShrunk;
  // Own offset and its rate on the schedule, at the scale (eq. 29).
  f.delta_i = f.scale * cfg_.schedule.Offset(self_, m.t_s);
  f.delta_rate_i = f.scale * cfg_.schedule.Rate(self_, m.t_s);
  out.delta = f.delta_i;  // recorded: the δ_i of e_i (eq. 12)
  out.delta_z =
      cfg_.heave.enabled ? cfg_.formation[static_cast<std::size_t>(self_)].depth_offset : 0.0;
  return f;
}

RelativeState OnboardController::TrackRelative(const Track& tr, double age) const {
  // x_j − x_i: predicted over the observation's age at constant velocity,
  // against the own state of now; or the observation as it was taken.
  if (!cfg_.predict_neighbours) return tr.held;
  RelativeState rel;
  rel.p_n = tr.q + age * tr.v_n - now_.p_odo;
  rel.v_n = tr.v_n - now_.v_n;
  rel.psi = WrapAngle(tr.psi + age * tr.r - now_.psi);
  rel.r = tr.r - now_.r;
  return rel;
}

void OnboardController::AddLink(const RelativeState& rel, const Vector2d& delta_j,
                                const Vector2d& delta_rate_j, const HeaveLink* heave,
                                StepLinks& links) {
  links_[links.n++] = ConsensusLink{1.0, rel, delta_j, delta_rate_j};
  if (heave != nullptr && cfg_.heave.enabled) heave_links_[links.n_heave++] = *heave;
}

void OnboardController::AddNeighbourLinks(const Measurement& m, double scale, double psi,
                                          StepLinks& links) {
  const Matrix2d rt = Rot2(psi).transpose();
  for (int t = 0; t < n_tracks_; ++t) {
    const Track& tr = tracks_[t];
    const double age = m.t_s - tr.stamp;
    if (!tr.valid || age > cfg_.max_observation_age_s) continue;
    const RelativeState rel = TrackRelative(tr, age);
    // Every vehicle in view is kept clear of (eq. 27); only the graph's
    // neighbours enter e_i. A lost vehicle is still a body in the water: an
    // obstacle, never a neighbour to keep formation with.
    rel_b_[links.n_rel++] = rt * rel.p_n;
    if (t >= n_graph_ || IsLost(tr.id)) continue;
    HeaveLink h;  // z_j − z_i, predicted as the horizontal part is
    h.dz = cfg_.predict_neighbours ? tr.z + age * tr.z_rate - now_.depth : tr.z - now_.depth;
    h.dz_rate = tr.z_rate - now_.depth_rate;
    h.delta_j = cfg_.formation[static_cast<std::size_t>(tr.member)].depth_offset;
    AddLink(rel, scale * cfg_.schedule.Offset(tr.member, m.t_s),
            scale * cfg_.schedule.Rate(tr.member, m.t_s), &h, links);
    links.oldest_age_s = std::max(links.oldest_age_s, age);
  }
}

void OnboardController::AddHoldStationLinks(const Measurement& m, double scale, StepLinks& links,
                                            OnboardOutput& out) {
  out.mode |= kModeNoNeighbour;
  // Nobody fresh in sight: hold station in the formation relative to the
  // last estimates of the live neighbours, taken as standing still there.
  for (int t = 0; t < n_graph_; ++t) {
    const Track& tr = tracks_[t];
    if (!tr.valid || IsLost(tr.id)) continue;
    RelativeState rel;
    rel.p_n = tr.q - now_.p_odo;
    rel.v_n = -now_.v_n;
    rel.psi = WrapAngle(tr.psi - now_.psi);
    rel.r = -now_.r;
    AddLink(rel, scale * cfg_.schedule.Offset(tr.member, m.t_s),
            scale * cfg_.schedule.Rate(tr.member, m.t_s), nullptr, links);
    out.oldest_observation_age_s = std::max(out.oldest_observation_age_s, m.t_s - tr.stamp);
  }
  if (links.n > 0) out.mode |= kModeHoldStation;
}

void OnboardController::UpdateReferenceHold(const Measurement& m, OnboardOutput& out) {
  // Holding the reference (the supervisor is lost and the policy says
  // hold): freeze the path time; on release go on from where it stopped.
  const double path_t = m.t_s - path_time_offset_;
  if (hold_requested_ && !holding_ && path_) {
    holding_ = true;
    hold_path_t_ = path_t;
  } else if (!hold_requested_ && holding_) {
    holding_ = false;
    path_time_offset_ = m.t_s - hold_path_t_;
  }
  if (holding_) out.mode |= kModeHoldReference;
}

void OnboardController::AddReferenceLink(const Measurement& m, bool leads, const OwnNow& own,
                                         StepLinks& links) {
  // a_iL = 1 for the original leader as configured, else for whoever leads.
  const bool senses_reference = cfg_.leader ? cfg_.senses_reference : leads;
  if (!senses_reference || !m.has_fix) return;
  ReferenceState ref;
  if (!LeaderReference(m, ref)) return;
  RelativeState rel;  // x_L − x_i, from the fix
  rel.p_n = ref.p_n - m.eta.head<2>();
  rel.psi = WrapAngle(ref.psi - own.psi);
  rel.v_n = ref.v_n - Rot2(own.psi) * own.nu.head<2>();
  rel.r = ref.r - own.nu[2];
  HeaveLink h;  // z_L − z_i, from the pressure sensor
  h.dz = ref.z - m.depth;
  h.dz_rate = ref.z_rate - m.depth_rate;
  h.delta_j = 0.0;
  AddLink(rel, Vector2d::Zero(), Vector2d::Zero(), &h, links);
}

void OnboardController::DanncStep(const Measurement& m, const OwnNow& own,
                                  const FormationTarget& target, const StepLinks& links,
                                  OnboardOutput& out) {
  ControllerInput in;
  in.t_s = m.t_s;
  in.psi = own.psi;
  in.nu = own.nu;
  in.delta_i = target.delta_i;
  in.delta_rate_i = target.delta_rate_i;
  in.links = std::span<const ConsensusLink>(links_.data(), links.n);
  in.neighbours_b = std::span<const Vector2d>(rel_b_.data(), links.n_rel);
  in.obstacles = std::span<const ObstacleObservation>(obstacles_.data(),
                                                      static_cast<std::size_t>(links.n_obstacles));
  in.formation_scale = target.scale;
  if (ctrl_.Step(in, cfg_.control_period_s, out.terms) != StepStatus::kOk)
    out.mode |= kModeInvalidInput;
  out.tau = out.terms.tau;
  if (!cfg_.heave.enabled || (out.mode & kModeInvalidInput)) return;
  // Depth: the vertical consensus law (eq. 12–13 on z, control/heave.hpp).
  const HeaveOutput h = HeaveForce(
      cfg_.formation[static_cast<std::size_t>(self_)].depth_offset,
      std::span<const HeaveLink>(heave_links_.data(), static_cast<std::size_t>(links.n_heave)),
      heave_gains_, cfg_.heave.net_weight_n);
  if (std::isfinite(h.tau_z)) {
    out.tau_z = h.tau_z;
    out.e_z = h.e_z;
  } else {
    out.mode |= kModeInvalidInput;
    out.tau.setZero();
  }
}

}  // namespace shoal
