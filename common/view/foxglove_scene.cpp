// SPDX-License-Identifier: Apache-2.0
// The Foxglove 3D picture of a run: foxglove.SceneUpdate entities in the
// "ned" frame, and foxglove.FrameTransforms placing "ned" under Foxglove's
// z-up "world" and each drone's body frame under "ned".

#include <cmath>
#include <nlohmann/json.hpp>

#include "view/view_model.hpp"

namespace shoal::view {
namespace {

using nlohmann::json;

json Time(std::int64_t ns) {
  const std::int64_t t = std::max<std::int64_t>(ns, 0);
  return {{"sec", t / 1'000'000'000}, {"nsec", t % 1'000'000'000}};
}
json Vec(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }
json Color(double r, double g, double b, double a) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}
/// Quaternion of roll phi, pitch theta, yaw psi (ZYX, the NED convention).
json Quat(double phi, double theta, double psi) {
  const double cr = std::cos(phi / 2), sr = std::sin(phi / 2);
  const double cp = std::cos(theta / 2), sp = std::sin(theta / 2);
  const double cy = std::cos(psi / 2), sy = std::sin(psi / 2);
  return {{"x", sr * cp * cy - cr * sp * sy},
          {"y", cr * sp * cy + sr * cp * sy},
          {"z", cr * cp * sy - sr * sp * cy},
          {"w", cr * cp * cy + sr * sp * sy}};
}
json Pose(double x, double y, double z, json orientation) {
  return {{"position", Vec(x, y, z)}, {"orientation", std::move(orientation)}};
}

/// An empty SceneEntity in the NED frame, every primitive list present.
json Entity(const std::string& id, std::int64_t ns) {
  json e = {{"timestamp", Time(ns)}, {"frame_id", "ned"},     {"id", id},
            {"lifetime", Time(0)},   {"frame_locked", false}, {"metadata", json::array()}};
  for (const char* k :
       {"arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"})
    e[k] = json::array();
  return e;
}
json LineStrip(json points, json color, double thickness) {
  return {{"type", 0},  // LINE_STRIP
          {"pose", Pose(0, 0, 0, Quat(0, 0, 0))},
          {"thickness", thickness},
          {"scale_invariant", true},
          {"points", std::move(points)},
          {"color", std::move(color)},
          {"colors", json::array()},
          {"indices", json::array()}};
}

json ModeColor(const std::string& mode) {
  if (mode == "leading") return Color(0.95, 0.65, 0.1, 1);
  if (mode == "armed") return Color(0.2, 0.55, 0.95, 1);
  if (mode == "stale") return Color(0.9, 0.85, 0.1, 1);
  if (mode == "failsafe" || mode == "lost") return Color(0.9, 0.15, 0.15, 1);
  return Color(0.6, 0.6, 0.6, 1);
}

}  // namespace

std::string ViewModel::FoxgloveSceneJson() const {
  json entities = json::array();
  const Drone* leader = Find(LeaderNow());
  for (const Drone& d : drones_) {
    if (!d.pose) continue;
    const VehiclePose& p = *d.pose;
    const std::string mode = ComputeMode(d);
    json e = Entity("drone-" + std::to_string(d.id), now_ns_);
    const json pose = Pose(p.x, p.y, p.z, Quat(p.phi, p.theta, p.psi));
    const json color = ModeColor(mode);
    // A BlueROV-sized hull (0.46 x 0.34 x 0.25 m) and an arrow along surge.
    e["cubes"].push_back({{"pose", pose}, {"size", Vec(0.46, 0.34, 0.25)}, {"color", color}});
    e["arrows"].push_back({{"pose", pose},
                           {"shaft_length", 0.5},
                           {"shaft_diameter", 0.06},
                           {"head_length", 0.2},
                           {"head_diameter", 0.14},
                           {"color", color}});
    e["texts"].push_back({{"pose", Pose(p.x, p.y, p.z - 0.5, Quat(0, 0, 0))},
                          {"billboard", true},
                          {"font_size", 14},
                          {"scale_invariant", true},
                          {"color", Color(1, 1, 1, 1)},
                          {"text", std::to_string(d.id) + " " + mode}});
    if (const auto slot = SlotOf(d, leader))
      e["spheres"].push_back({{"pose", Pose(slot->first, slot->second, p.z, Quat(0, 0, 0))},
                              {"size", Vec(0.2, 0.2, 0.2)},
                              {"color", Color(0.3, 0.9, 0.4, 0.6)}});
    entities.push_back(std::move(e));
  }
  json world = Entity("world", now_ns_);
  const double t_s = static_cast<double>(now_ns_) * 1e-9;
  for (const ObstacleSpec& o : scenario_.obstacles)
    world["cylinders"].push_back({{"pose", Pose(o.At(t_s).x(), o.At(t_s).y(), 0, Quat(0, 0, 0))},
                                  {"size", Vec(2 * o.radius, 2 * o.radius, 3)},
                                  {"bottom_scale", 1},
                                  {"top_scale", 1},
                                  {"color", Color(0.55, 0.35, 0.2, 0.8)}});
  for (const PassageSpec& ps : scenario_.passages) {
    const Vector2d dir = ps.end - ps.start;
    const double n = dir.norm();
    if (n <= 0) continue;
    const Vector2d side = Vector2d(-dir.y() / n, dir.x() / n) * (ps.width / 2);
    for (const Vector2d& o : {side, Vector2d(-side)})
      world["lines"].push_back(
          LineStrip(json::array({Vec(ps.start.x() + o.x(), ps.start.y() + o.y(), 0),
                                 Vec(ps.end.x() + o.x(), ps.end.y() + o.y(), 0)}),
                    Color(0.8, 0.8, 0.8, 1), 3));
  }
  json path = json::array();
  for (const Vector2d& w : scenario_.reference.waypoints) path.push_back(Vec(w.x(), w.y(), 0));
  if (!path.empty()) world["lines"].push_back(LineStrip(path, Color(0.4, 0.8, 1, 0.8), 2));
  entities.push_back(std::move(world));
  return json{{"deletions", json::array()}, {"entities", entities}}.dump();
}

std::string ViewModel::FoxgloveTfJson() const {
  // NED under ENU "world": x_enu = y_ned, y_enu = x_ned, z_enu = -z_ned, the
  // rotation of pi about the axis (1, 1, 0)/sqrt(2).
  const double h = std::sqrt(0.5);
  json transforms = json::array();
  transforms.push_back({{"timestamp", Time(now_ns_)},
                        {"parent_frame_id", "world"},
                        {"child_frame_id", "ned"},
                        {"translation", Vec(0, 0, 0)},
                        {"rotation", {{"x", h}, {"y", h}, {"z", 0.0}, {"w", 0.0}}}});
  for (const Drone& d : drones_) {
    if (!d.pose) continue;
    const VehiclePose& p = *d.pose;
    transforms.push_back({{"timestamp", Time(now_ns_)},
                          {"parent_frame_id", "ned"},
                          {"child_frame_id", "drone-" + std::to_string(d.id)},
                          {"translation", Vec(p.x, p.y, p.z)},
                          {"rotation", Quat(p.phi, p.theta, p.psi)}});
  }
  return json{{"transforms", transforms}}.dump();
}

}  // namespace shoal::view
