// SPDX-License-Identifier: Apache-2.0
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
#include "sim/verdict.hpp"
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

namespace {

/// The run folder's telemetry.csv and events.log (neither without a folder).
struct RunFolder {
  /// Creates the folder `dir` with its telemetry.csv, events.log and
  /// scene.json; nothing when dir is empty.
  RunFolder(const Scenario& s, const std::string& dir) {
    if (dir.empty()) return;
    std::filesystem::create_directories(dir);
    csv = std::make_unique<TelemetryWriter>(dir + "/telemetry.csv");
    events.open(dir + "/events.log");
    WriteScene(s, dir + "/scene.json");
  }
  /// One line of events.log at simulated time t (s).
  void Log(double t, const std::string& what) {
    if (events) events << fmt::format("{:10.3f} {}\n", t, what);
  }

  std::unique_ptr<TelemetryWriter> csv;
  std::ofstream events;
};

/// One on-board controller per vehicle of the scenario, in its order.
std::vector<std::unique_ptr<OnboardController>> MakeDrones(const Scenario& s) {
  std::vector<std::unique_ptr<OnboardController>> drones;
  for (const VehicleSpec& v : s.vehicles)
    drones.push_back(std::make_unique<OnboardController>(MakeOnboardConfig(s, v.id)));
  return drones;
}

/// What the metrics take of one drone's step: its truth and its controller's output.
void FillSample(const VehicleTruth& vt, const OnboardOutput& out, DroneSample& d) {
  d.id = vt.id;
  d.eta = vt.state.eta;
  d.nu = vt.state.nu;
  d.z = vt.state.z;
  d.tau_cmd = out.tau;
  d.tau_applied = vt.tau_applied;
  d.e_psi = out.terms.e[2];
  d.c = out.terms.c;
  d.w_norm = out.terms.w_norm;
  d.s = out.terms.s;
  d.formation_scale = out.formation_scale;
  d.detour_active = out.detour_active;
}

/// The leader's story in events.log: its detour begins and ends, the
/// formation shrinks for a passage and grows back.
class LeaderEvents {
 public:
  void Note(double t, const OnboardOutput& out, const Detour& dt, RunFolder& folder) {
    if (out.detour_active != detour_was_) {
      folder.Log(t, out.detour_active
                        ? fmt::format(
                              "leader: obstacle detour begins (obstacle at ({:.2f}, {:.2f}), "
                              "shift {:+.2f} m, ramps s = [{:.1f}, {:.1f}] and [{:.1f}, {:.1f}] m)",
                              dt.obstacle.x(), dt.obstacle.y(), dt.shift, dt.s_begin, dt.s_full,
                              dt.s_release, dt.s_end)
                        : std::string("leader: detour ends"));
    }
    detour_was_ = out.detour_active;
    const double sc = out.formation_scale;
    if ((sc < 1.0) != (scale_was_ < 1.0))
      folder.Log(t,
                 sc < 1.0 ? "formation: shrinking for a passage" : "formation: back to full size");
    scale_was_ = sc;
  }

 private:
  bool detour_was_ = false;
  double scale_was_ = 1.0;
};

/// The closed loop of the harness: one world, one on-board controller per
/// vehicle, the metrics and the run folder.
class InProcessRun {
 public:
  InProcessRun(const Scenario& s, const HarnessOptions& opt)
      : s_(s),
        opt_(opt),
        world_(s),
        drones_(MakeDrones(s)),
        folder_(s, opt.out_dir),
        metrics_(s),
        samples_(static_cast<std::size_t>(world_.size())),
        outs_(static_cast<std::size_t>(world_.size())) {
    folder_.Log(0.0, "run start: scenario " + s.name + ", in-process harness, lockstep");
  }

  /// Control step k: every drone measures and computes its command, the
  /// world takes the commands and acoustic messages, the step is recorded,
  /// and the world advances. False when the run diverged (it ends there).
  bool Step(std::uint64_t k) {
    const double t = world_.time();
    const int n = world_.size();
    for (int i = 0; i < n; ++i) {
      world_.Measure(i, m_);
      drones_[i]->Step(m_, outs_[i]);
    }
    for (int i = 0; i < n; ++i) {
      world_.SetCommand(i, outs_[i].tau, outs_[i].tau_z);
      if (outs_[i].send_acoustic) world_.SendAcoustic(i, outs_[i].acoustic);
    }
    for (int i = 0; i < n; ++i) Record(k, t, i);
    metrics_.Add(t, samples_);
    if (!metrics_.divergence().empty()) {
      folder_.Log(t, "diverged: " + metrics_.divergence());
      return false;  // a run that blew up ends here, with the numbers of before
    }
    world_.Advance();
    return true;
  }

  /// The summary (wall_s: the run's wall time, s) with the run's verdict,
  /// judged as the supervisor judges a distributed run (sim/verdict.hpp),
  /// also written to summary.json.
  nlohmann::json Finish(double wall_s, Verdict& verdict) {
    nlohmann::json summary = metrics_.Summary(wall_s);
    summary["mode"] = "in-process";
    verdict = Judge(summary);
    summary["result"] = verdict.result;
    summary["reason"] = verdict.reason;
    summary["failed_by"] = verdict.failed_by;
    folder_.Log(world_.time(), fmt::format("run end: {} ({})", verdict.result, verdict.reason));
    if (!opt_.out_dir.empty()) {
      folder_.csv->Flush();
      WriteJson(summary, opt_.out_dir + "/summary.json");
    }
    return summary;
  }

 private:
  /// One process, no transport: nothing is lost, missed or left unrecorded;
  /// a run ends early only when it diverged.
  Verdict Judge(const nlohmann::json& summary) const {
    VerdictInput in;
    if (!metrics_.divergence().empty()) {
      in.code = 3;
      in.reason = fmt::format("diverged at {:.2f} s: {}", metrics_.divergence_time(),
                              metrics_.divergence());
    } else {
      in.reason = "completed";
    }
    in.leading = s_.LeaderId();
    in.collisions = summary["collisions"].get<int>();
    in.below_d_in = metrics_.below_d_in_reason();
    in.unstable = metrics_.unstable();
    in.unstable_t_s = metrics_.unstable_time();
    in.lockstep = true;
    in.failsafes = summary["failsafes"].get<int>();
    return JudgeRun(in);
  }

  /// Drone i's step k at time t: its sample for the metrics, its telemetry
  /// row, and the leader's events.
  void Record(std::uint64_t k, double t, int i) {
    const VehicleTruth& vt = world_.truth()[i];
    FillSample(vt, outs_[i], samples_[i]);
    if (folder_.csv || opt_.on_row) {
      row_.step = k;
      row_.t_s = t;
      row_.id = vt.id;
      row_.truth = vt.state;
      row_.tau_applied = vt.tau_applied;
      row_.tau_applied_z = vt.tau_applied_z;
      row_.out = outs_[i];
      if (folder_.csv) folder_.csv->Write(row_);
      if (opt_.on_row) opt_.on_row(row_);
    }
    if (vt.id == s_.LeaderId()) leader_.Note(t, outs_[i], drones_[i]->detour(), folder_);
  }

  const Scenario& s_;
  const HarnessOptions& opt_;
  World world_;
  std::vector<std::unique_ptr<OnboardController>> drones_;
  RunFolder folder_;
  RunMetrics metrics_;
  std::vector<DroneSample> samples_;
  std::vector<OnboardOutput> outs_;
  Measurement m_;
  TelemetryRow row_;
  LeaderEvents leader_;
};

}  // namespace

HarnessResult RunHarness(const Scenario& s, const HarnessOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  InProcessRun run(s, opt);
  const std::uint64_t steps = s.Steps();
  for (std::uint64_t k = 0; k < steps; ++k)
    if (!run.Step(k)) break;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  HarnessResult r;
  Verdict verdict;
  r.summary = run.Finish(wall, verdict);
  r.code = verdict.code;
  return r;
}

}  // namespace shoal
