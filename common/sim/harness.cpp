#include "sim/harness.hpp"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "control/onboard_controller.hpp"
#include "scenario/onboard_config.hpp"
#include "sim/metrics.hpp"
#include "sim/world.hpp"

namespace shoal {

void WriteJson(const nlohmann::json& j, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write '" + path + "'");
  f << j.dump(2) << "\n";
  if (!f) throw std::runtime_error("error writing '" + path + "'");
}

void WriteScene(const Scenario& s, const std::string& path) {
  nlohmann::json j;
  j["name"] = s.name;
  j["waypoints"] = nlohmann::json::array();
  for (const Vector2d& w : s.reference.waypoints) j["waypoints"].push_back({w.x(), w.y()});
  j["obstacles"] = nlohmann::json::array();
  for (const ObstacleSpec& o : s.obstacles)
    j["obstacles"].push_back({{"center", {o.center.x(), o.center.y()}},
                              {"radius", o.radius},
                              {"velocity", {o.velocity.x(), o.velocity.y()}}});
  j["passages"] = nlohmann::json::array();
  for (const PassageSpec& p : s.passages)
    j["passages"].push_back({{"start", {p.start.x(), p.start.y()}},
                             {"end", {p.end.x(), p.end.y()}},
                             {"width", p.width},
                             {"delta", p.delta}});
  j["vehicles"] = nlohmann::json::array();
  for (const VehicleSpec& v : s.vehicles)
    j["vehicles"].push_back({{"id", v.id},
                             {"leader", v.leader},
                             {"offset", {v.offset.x(), v.offset.y()}},
                             {"depth_offset", v.depth_offset}});
  // δ(t): each shape change's offsets (by vehicle, in the order above).
  j["formation_changes"] = nlohmann::json::array();
  for (const FormationStage& st : s.schedule.stages()) {
    nlohmann::json offsets = nlohmann::json::array();
    for (const Vector2d& o : st.offsets) offsets.push_back({o.x(), o.y()});
    j["formation_changes"].push_back(
        {{"at_s", st.at_s}, {"duration_s", st.duration_s}, {"offsets", offsets}});
  }
  j["model"] = s.model;
  j["collision_avoidance"] = {{"enabled", s.collision_avoidance.enabled},
                              {"d_in", s.collision_avoidance.d_in},
                              {"d_out", s.collision_avoidance.d_out}};
  WriteJson(j, path);
}

HarnessResult RunHarness(const Scenario& s, const HarnessOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  World world(s);
  std::vector<std::unique_ptr<OnboardController>> drones;
  for (const VehicleSpec& v : s.vehicles)
    drones.push_back(std::make_unique<OnboardController>(MakeOnboardConfig(s, v.id)));

  std::unique_ptr<TelemetryWriter> csv;
  std::ofstream events;
  if (!opt.out_dir.empty()) {
    std::filesystem::create_directories(opt.out_dir);
    csv = std::make_unique<TelemetryWriter>(opt.out_dir + "/telemetry.csv");
    events.open(opt.out_dir + "/events.log");
    WriteScene(s, opt.out_dir + "/scene.json");
  }
  auto log = [&events](double t, const std::string& what) {
    if (events) events << fmt::format("{:10.3f} {}\n", t, what);
  };
  log(0.0, "run start: scenario " + s.name + ", in-process harness, lockstep");

  RunMetrics metrics(s);
  const int n = world.size();
  std::vector<DroneSample> samples(n);
  std::vector<OnboardOutput> outs(n);
  Measurement m;
  TelemetryRow row;
  bool detour_was = false;
  double scale_was = 1.0;
  const std::uint64_t steps = s.Steps();
  for (std::uint64_t k = 0; k < steps; ++k) {
    const double t = world.time();
    for (int i = 0; i < n; ++i) {
      world.Measure(i, m);
      drones[i]->Step(m, outs[i]);
    }
    for (int i = 0; i < n; ++i) {
      world.SetCommand(i, outs[i].tau, outs[i].tau_z);
      if (outs[i].send_acoustic) world.SendAcoustic(i, outs[i].acoustic);
    }
    for (int i = 0; i < n; ++i) {
      const VehicleTruth& vt = world.truth()[i];
      DroneSample& d = samples[i];
      d.id = vt.id;
      d.eta = vt.state.eta;
      d.nu = vt.state.nu;
      d.z = vt.state.z;
      d.tau_cmd = outs[i].tau;
      d.tau_applied = vt.tau_applied;
      d.e_psi = outs[i].terms.e[2];
      d.c = outs[i].terms.c;
      d.w_norm = outs[i].terms.w_norm;
      d.s = outs[i].terms.s;
      d.formation_scale = outs[i].formation_scale;
      d.detour_active = outs[i].detour_active;
      if (csv || opt.on_row) {
        row.step = k;
        row.t_s = t;
        row.id = vt.id;
        row.truth = vt.state;
        row.tau_applied = vt.tau_applied;
        row.tau_applied_z = vt.tau_applied_z;
        row.out = outs[i];
        if (csv) csv->Write(row);
        if (opt.on_row) opt.on_row(row);
      }
      if (vt.id == s.LeaderId()) {
        if (outs[i].detour_active != detour_was) {
          const Detour& dt = drones[i]->detour();
          log(t, outs[i].detour_active
                     ? fmt::format(
                           "leader: obstacle detour begins (obstacle at ({:.2f}, {:.2f}), "
                           "shift {:+.2f} m, ramps s = [{:.1f}, {:.1f}] and [{:.1f}, {:.1f}] m)",
                           dt.obstacle.x(), dt.obstacle.y(), dt.shift, dt.s_begin, dt.s_full,
                           dt.s_release, dt.s_end)
                     : std::string("leader: detour ends"));
        }
        detour_was = outs[i].detour_active;
        const double sc = outs[i].formation_scale;
        if ((sc < 1.0) != (scale_was < 1.0))
          log(t, sc < 1.0 ? "formation: shrinking for a passage" : "formation: back to full size");
        scale_was = sc;
      }
    }
    metrics.Add(t, samples);
    if (!metrics.divergence().empty()) {
      log(t, "diverged: " + metrics.divergence());
      break;  // a run that blew up ends here, with the numbers of before
    }
    world.Advance();
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  HarnessResult r;
  r.summary = metrics.Summary(wall);
  r.summary["mode"] = "in-process";
  log(world.time(), "run end");
  if (!opt.out_dir.empty()) {
    csv->Flush();
    WriteJson(r.summary, opt.out_dir + "/summary.json");
  }
  return r;
}

}  // namespace shoal
