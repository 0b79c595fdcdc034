// SPDX-License-Identifier: Apache-2.0
// The recorded formation offset δ_i(t) (telemetry.csv delta_x, delta_y,
// delta_z): the own slot of the formation schedule at the step's time, times
// the formation scale, in the NED frame of the recorded positions — the
// offset the formation error e_i is measured against, so a converged
// formation has p_i − δ_i = p_L − δ_L for every drone (eq. 12).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "sim/harness.hpp"

using namespace shoal;

namespace {

Scenario Load(const std::string& name) {
  return LoadScenario(std::string(SHOAL_SCENARIOS_DIR) + "/" + name + ".yaml");
}

/// Every row of a harness run, by step and then by drone id.
std::map<std::uint64_t, std::map<int, TelemetryRow>> Rows(const Scenario& s,
                                                          const std::string& out_dir = "") {
  std::map<std::uint64_t, std::map<int, TelemetryRow>> rows;
  HarnessOptions opt;
  opt.out_dir = out_dir;
  opt.on_row = [&rows](const TelemetryRow& r) { rows[r.step][r.id] = r; };
  RunHarness(s, opt);
  return rows;
}

std::uint64_t StepOf(const Scenario& s, double t) {
  return static_cast<std::uint64_t>(std::llround(t / s.ControlPeriod()));
}

/// Largest |(p_i − δ_i) − (p_L − δ_L)| over the drones of one step (m): how
/// far the formation is from the recorded offsets, leader L at the origin.
double OffFormation(const std::map<int, TelemetryRow>& step, int leader) {
  const TelemetryRow& l = step.at(leader);
  const Vector2d origin = l.truth.eta.head<2>() - l.out.delta;
  double worst = 0.0;
  for (const auto& [id, r] : step)
    worst = std::max(worst, (r.truth.eta.head<2>() - r.out.delta - origin).norm());
  return worst;
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

}  // namespace

TEST_CASE("recorded delta: the schedule's slot before, during and after a shape change",
          "[telemetry][formation]") {
  // The paper's triangle becomes a column behind the leader at 100 s, blended
  // over 20 s (eq. 29, quintic s(τ)); the leader keeps its slot.
  Scenario s = Load("paper-formation");
  std::vector<Vector2d> initial, column;
  for (const VehicleSpec& v : s.vehicles) initial.push_back(v.offset);
  column = {initial[0], initial[0] - Vector2d(10.0, 0.0), initial[0] - Vector2d(20.0, 0.0)};
  s.schedule = FormationSchedule(initial, {FormationStage{100.0, 20.0, column}});
  const auto rows = Rows(s);
  const int leader = s.LeaderId();

  for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
    const int id = s.vehicles[k].id;
    INFO("drone " << id);
    const TelemetryRow& before = rows.at(StepOf(s, 99.0)).at(id);
    const TelemetryRow& mid = rows.at(StepOf(s, 110.0)).at(id);  // τ = 1/2: s = 1/2
    const TelemetryRow& after = rows.at(StepOf(s, 130.0)).at(id);
    CHECK(before.out.formation_scale == 1.0);  // no passage in this mission
    CHECK(before.out.delta == initial[k]);
    CHECK(after.out.delta == column[k]);
    const Vector2d half = 0.5 * (initial[k] + column[k]);
    CHECK(mid.out.delta.x() == Approx(half.x()).margin(1e-12));
    CHECK(mid.out.delta.y() == Approx(half.y()).margin(1e-12));
    CHECK(mid.out.delta_z == 0.0);  // 3-DOF: no depth control
  }
  // The formation the drones converge to is the one recorded: in the
  // triangle before the change (converged from 34 s), in the column after.
  CHECK(OffFormation(rows.at(StepOf(s, 95.0)), leader) < 0.1);
  CHECK(OffFormation(rows.at(StepOf(s, 215.0)), leader) < 0.1);
  // ... and not to the other shape: the relation tells them apart.
  std::map<int, TelemetryRow> wrong = rows.at(StepOf(s, 215.0));
  for (std::size_t k = 0; k < s.vehicles.size(); ++k)
    wrong.at(s.vehicles[k].id).out.delta = initial[k];
  CHECK(OffFormation(wrong, leader) > 5.0);
}

TEST_CASE("recorded delta: scaled by the formation scale inside a passage",
          "[telemetry][formation]") {
  const Scenario s = Load("paper-narrow-area");
  const auto rows = Rows(s);
  const int leader = s.LeaderId();
  int shrunk = 0;
  for (const auto& [step, drones] : rows) {
    for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
      const TelemetryRow& r = drones.at(s.vehicles[k].id);
      REQUIRE(r.out.delta == r.out.formation_scale * s.vehicles[k].offset);
      if (r.out.formation_scale < 0.7) ++shrunk;
    }
  }
  CHECK(shrunk > 1000);  // 6 m of 10 m: well inside the passage
  // Inside the passage (the pairs at 6 m, summary passage_pair_distance_m)
  // the drones hold the scaled offsets, not the nominal ones.
  const std::uint64_t inside = StepOf(s, 130.0);
  REQUIRE(rows.at(inside).at(leader).out.formation_scale == Approx(0.6).margin(1e-9));
  CHECK(OffFormation(rows.at(inside), leader) < 0.5);
}

TEST_CASE("recorded delta: the telemetry.csv columns, delta_z the 6-DOF depth offset",
          "[telemetry][formation][6dof]") {
  Scenario s = Load("bluerov2-depth");
  s.duration_s = 0.2;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("shoal-delta-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto rows = Rows(s, dir.string());
  std::ifstream in(dir / "telemetry.csv");
  std::string line;
  REQUIRE(std::getline(in, line));
  const std::vector<std::string> names = SplitCsv(line);
  REQUIRE(names.size() >= 3);
  const std::size_t n = names.size();
  CHECK(names[n - 4] == "u_oa_n");  // appended after the last columns of before
  CHECK(names[n - 3] == "delta_x");
  CHECK(names[n - 2] == "delta_y");
  CHECK(names[n - 1] == "delta_z");
  long checked = 0;
  for (const auto& [step, drones] : rows) {
    for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
      const TelemetryRow& r = drones.at(s.vehicles[k].id);
      REQUIRE(std::getline(in, line));
      const std::vector<std::string> f = SplitCsv(line);
      REQUIRE(f.size() == n);
      CHECK(std::stoi(f[2]) == s.vehicles[k].id);
      CHECK(std::stod(f[n - 3]) == r.out.delta.x());
      CHECK(std::stod(f[n - 2]) == r.out.delta.y());
      CHECK(std::stod(f[n - 1]) == s.vehicles[k].depth_offset);  // 0, 1, −1 m: not scaled
      ++checked;
    }
  }
  CHECK(checked == 20 * 3);
  std::filesystem::remove_all(dir);
}
