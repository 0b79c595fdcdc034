// SPDX-License-Identifier: Apache-2.0
#include "view/view_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "control/onboard_controller.hpp"

namespace shoal::view {

std::string RunIdText(std::uint64_t run_id) { return fmt::format("{:#x}", run_id); }

namespace {

using nlohmann::json;

json Time(std::int64_t ns) {
  const std::int64_t t = std::max<std::int64_t>(ns, 0);
  return {{"sec", t / 1'000'000'000}, {"nsec", t % 1'000'000'000}};
}

/// The two walls of a passage: its centre line offset by ±width/2.
std::array<std::array<double, 4>, 2> Walls(const PassageSpec& p) {
  const Vector2d d = p.end - p.start;
  const double n = d.norm();
  const Vector2d side = n > 0 ? Vector2d(-d.y() / n, d.x() / n) * (p.width / 2) : Vector2d(0, 0);
  std::array<std::array<double, 4>, 2> w{};
  for (int k = 0; k < 2; ++k) {
    const Vector2d o = k == 0 ? side : Vector2d(-side);
    w[k] = {p.start.x() + o.x(), p.start.y() + o.y(), p.end.x() + o.x(), p.end.y() + o.y()};
  }
  return w;
}

std::string SceneText(const Scenario& s, std::uint64_t run_id) {
  json obstacles = json::array(), walls = json::array(), path = json::array(), ids = json::array();
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  const auto grow = [&](double x, double y, double r) {
    xmin = std::min(xmin, x - r), xmax = std::max(xmax, x + r);
    ymin = std::min(ymin, y - r), ymax = std::max(ymax, y + r);
  };
  for (const ObstacleSpec& o : s.obstacles) {
    obstacles.push_back({{"x", o.center.x()},
                         {"y", o.center.y()},
                         {"r", o.radius},
                         {"vx", o.velocity.x()},
                         {"vy", o.velocity.y()}});
    grow(o.center.x(), o.center.y(), o.radius);
  }
  for (const PassageSpec& p : s.passages)
    for (const auto& w : Walls(p)) {
      walls.push_back({{"x0", w[0]}, {"y0", w[1]}, {"x1", w[2]}, {"y1", w[3]}});
      grow(w[0], w[1], 0), grow(w[2], w[3], 0);
    }
  for (const Vector2d& p : s.reference.waypoints) {
    path.push_back({p.x(), p.y()});
    grow(p.x(), p.y(), 0);
  }
  for (const VehicleSpec& v : s.vehicles) ids.push_back(v.id);
  if (!std::isfinite(xmin)) xmin = ymin = -10, xmax = ymax = 10;
  return json{{"run_id", RunIdText(run_id)},
              {"scenario", s.name},
              {"dt", s.ControlPeriod()},
              {"steps", s.Steps()},
              {"d_in", s.collision_avoidance.d_in},
              {"leader", s.LeaderId()},
              {"drones", ids},
              {"obstacles", obstacles},
              {"walls", walls},
              {"path", path},
              {"bounds", {{"xmin", xmin}, {"xmax", xmax}, {"ymin", ymin}, {"ymax", ymax}}}}
      .dump();
}

}  // namespace

ViewModel::ViewModel(const Scenario& scenario, std::uint64_t run_id, int every_steps)
    : scenario_(scenario),
      run_id_(run_id),
      every_steps_(every_steps),
      d_in_(scenario.collision_avoidance.d_in),
      scene_json_(SceneText(scenario, run_id)) {
  if (every_steps <= 0)
    throw std::invalid_argument("view: every_steps must be > 0, not " +
                                std::to_string(every_steps));
  for (const VehicleSpec& v : scenario.vehicles)
    drones_.push_back(Drone{v.id, {}, {}, {}, false, ""});
}

ViewModel::Drone* ViewModel::Find(int id) {
  for (Drone& d : drones_)
    if (d.id == id) return &d;
  return nullptr;
}
const ViewModel::Drone* ViewModel::Find(int id) const {
  return const_cast<ViewModel*>(this)->Find(id);
}

// The leading drone: a successor that says so, else the scenario's leader
// while it is not lost.
int ViewModel::LeaderNow() const {
  for (const Drone& d : drones_)
    if (!d.gone && d.report && (d.report->mode & kModeSuccessor) != 0) return d.id;
  const int leader = scenario_.LeaderId();
  const Drone* l = Find(leader);
  return l != nullptr && !l->gone ? leader : -1;
}

std::string ViewModel::ComputeMode(const Drone& d) const {
  if (d.gone) return "lost";
  if (!d.state) return "starting";
  switch (*d.state) {
    case DroneState::kStarting:
      return "starting";
    case DroneState::kReady:
      return "ready";
    case DroneState::kStale:
      return "stale";
    case DroneState::kFailsafe:
      return "failsafe";
    case DroneState::kDone:
      return "done";
    case DroneState::kDisarmed:
      return "disarmed";
    case DroneState::kRunning:
      break;
  }
  return d.id == LeaderNow() ? "leading" : "armed";
}

std::string ViewModel::ModeOf(int id) const {
  const Drone* d = Find(id);
  return d == nullptr ? "unknown" : ComputeMode(*d);
}

void ViewModel::Event(int level, const std::string& text, const Sink& sink) {
  // foxglove.Log: level 1 DEBUG, 2 INFO, 3 WARNING, 4 ERROR, 5 FATAL.
  const json j = {{"timestamp", Time(now_ns_)},
                  {"level", level},
                  {"message", text},
                  {"name", "shoal"},
                  {"file", ""},
                  {"line", 0}};
  sink({ViewChannel::kEvents, static_cast<std::uint64_t>(std::max<std::int64_t>(now_ns_, 0)),
        j.dump()});
}

// Compares every drone's mode with what was last shown: an event per change,
// and a frame at once when anything changed (a lost drone is seen at once,
// not at the next due step).
void ViewModel::NoteModes(const Sink& sink) {
  bool changed = false;
  for (Drone& d : drones_) {
    const std::string m = ComputeMode(d);
    if (m == d.mode) continue;
    if (!d.mode.empty()) {
      const int level = m == "lost" || m == "failsafe" ? 4 : m == "stale" ? 3 : 2;
      Event(level, "drone " + std::to_string(d.id) + ": " + d.mode + " -> " + m, sink);
    }
    d.mode = m;
    changed = true;
  }
  if (changed && have_truth_) EmitFrame(sink);
}

void ViewModel::OnTruth(std::uint64_t step, std::int64_t stamp_ns,
                        std::span<const VehiclePose> vehicles, const Sink& sink) {
  step_ = step;
  now_ns_ = std::max(now_ns_, stamp_ns);
  for (const VehiclePose& v : vehicles)
    if (Drone* d = Find(v.id)) d->pose = v;
  if (!have_truth_) {
    have_truth_ = true;
    run_state_ = "running";
  }
  if (step % static_cast<std::uint64_t>(every_steps_) == 0) EmitFrame(sink);
}

void ViewModel::OnTelemetry(const DroneReport& r, const Sink& sink) {
  Drone* d = Find(r.id);
  if (d == nullptr) return;
  const bool successor_was = d->report && (d->report->mode & kModeSuccessor) != 0;
  const bool detour_was = d->report && (d->report->mode & kModeDetour) != 0;
  d->report = r;
  now_ns_ = std::max(now_ns_, r.stamp_ns);
  if (((r.mode & kModeSuccessor) != 0) != successor_was) NoteModes(sink);
  if (d->id == LeaderNow() && ((r.mode & kModeDetour) != 0) != detour_was)
    Event(2, (r.mode & kModeDetour) != 0 ? "obstacle detour begins" : "obstacle detour ends", sink);
}

void ViewModel::OnDroneStatus(int id, DroneState state, const std::string& detail,
                              std::int64_t stamp_ns, const Sink& sink) {
  Drone* d = Find(id);
  if (d == nullptr) return;
  now_ns_ = std::max(now_ns_, stamp_ns);
  d->state = state;
  d->gone = false;
  if (!detail.empty() && (state == DroneState::kFailsafe || state == DroneState::kStale))
    Event(3, "drone " + std::to_string(id) + ": " + detail, sink);
  NoteModes(sink);
}

void ViewModel::OnDroneGone(int id, const Sink& sink) {
  Drone* d = Find(id);
  if (d == nullptr || d->gone) return;
  d->gone = true;
  NoteModes(sink);
}

void ViewModel::OnPlantStatus(const PlantStatusReport& s, const Sink& sink) {
  if (s.run_id != run_id_) return;
  misses_ = s.misses;
  lost_ = s.lost_drones;
  std::string state = run_state_;
  switch (s.state) {
    case PlantState::kDone:
      state = "done";
      break;
    case PlantState::kError:
      state = "error";
      break;
    case PlantState::kInterrupted:
      state = "interrupted";
      break;
    default:
      break;
  }
  if (state != run_state_) {
    run_state_ = state;
    Event(state == "done" ? 2 : 4,
          "plant: " + state + (s.detail.empty() ? "" : " (" + s.detail + ")"), sink);
    if (have_truth_) EmitFrame(sink);
  }
}

void ViewModel::OnRunCommand(RunCommand command, const Sink& sink) {
  const char* what = command == RunCommand::kConfigure ? "configure"
                     : command == RunCommand::kStart   ? "start"
                                                       : "stop";
  Event(2, std::string("run ") + what, sink);
}

void ViewModel::EmitFrame(const Sink& sink) {
  const auto t = static_cast<std::uint64_t>(std::max<std::int64_t>(now_ns_, 0));
  sink({ViewChannel::kFrame, t, FrameJson()});
  sink({ViewChannel::kFoxgloveScene, t, FoxgloveSceneJson()});
  sink({ViewChannel::kFoxgloveTf, t, FoxgloveTfJson()});
}

// The desired position of a follower: the leader's plus δ_i − δ_leader
// (eq. 12: the consensus error measures relative offsets).
std::optional<std::pair<double, double>> ViewModel::SlotOf(const Drone& d, const Drone* l) const {
  if (l == nullptr || d.id == l->id || !l->pose || !l->report || !d.report) return std::nullopt;
  return std::pair{l->pose->x + d.report->delta_x - l->report->delta_x,
                   l->pose->y + d.report->delta_y - l->report->delta_y};
}

std::string ViewModel::FrameJson() const {
  const int leader = LeaderNow();
  const Drone* l = Find(leader);
  json drones = json::array();
  for (const Drone& d : drones_) {
    if (!d.pose) continue;
    const VehiclePose& p = *d.pose;
    json slot = nullptr;
    if (const auto s = SlotOf(d, l)) slot = {{"x", s->first}, {"y", s->second}};
    drones.push_back({{"id", d.id},
                      {"x", p.x},
                      {"y", p.y},
                      {"z", p.z},
                      {"psi", p.psi},
                      {"u", std::hypot(p.u, p.v)},
                      {"slot", slot},
                      {"mode", ComputeMode(d)},
                      {"leading", d.id == leader}});
  }
  // Pairs closer than 3 d_in, nearest first; the nearest pair always.
  json pairs = json::array(), min_pair = nullptr;
  std::vector<std::tuple<double, int, int>> near;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < drones_.size(); ++a)
    for (std::size_t b = a + 1; b < drones_.size(); ++b) {
      if (!drones_[a].pose || !drones_[b].pose || drones_[a].gone || drones_[b].gone) continue;
      const double dist = std::hypot(drones_[a].pose->x - drones_[b].pose->x,
                                     drones_[a].pose->y - drones_[b].pose->y,
                                     drones_[a].pose->z - drones_[b].pose->z);
      if (dist < 3 * d_in_) near.emplace_back(dist, drones_[a].id, drones_[b].id);
      if (dist < best) {
        best = dist;
        min_pair = {{"a", drones_[a].id}, {"b", drones_[b].id}, {"d", dist}};
      }
    }
  std::sort(near.begin(), near.end());
  for (const auto& [dist, a, b] : near) pairs.push_back({{"a", a}, {"b", b}, {"d", dist}});
  json obstacles = json::array();
  const double t_s = static_cast<double>(now_ns_) * 1e-9;
  for (const ObstacleSpec& o : scenario_.obstacles) {
    const Vector2d c = o.At(t_s);
    obstacles.push_back({{"x", c.x()}, {"y", c.y()}, {"r", o.radius}});
  }
  return json{{"run_id", RunIdText(run_id_)},
              {"t", t_s},
              {"step", step_},
              {"steps", scenario_.Steps()},
              {"state", run_state_},
              {"drones", drones},
              {"pairs", pairs},
              {"min_pair", min_pair},
              {"obstacles", obstacles},
              {"misses", misses_},
              {"lost", lost_}}
      .dump();
}

}  // namespace shoal::view
