// SPDX-License-Identifier: Apache-2.0
// What the processes ask of a loaded scenario: its vehicles, its leader, the
// sensing graph, and who is cut off from the reference when vehicles are lost.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "control/leadership.hpp"
#include "scenario/scenario.hpp"

namespace shoal {

const VehicleSpec& Scenario::Vehicle(int id) const {
  const auto it = std::find_if(vehicles.begin(), vehicles.end(),
                               [id](const VehicleSpec& v) { return v.id == id; });
  if (it == vehicles.end()) {
    throw std::out_of_range("scenario '" + name + "' has no vehicle with id " + std::to_string(id));
  }
  return *it;
}

std::vector<int> CutOffFromReference(const Scenario& s, const std::vector<int>& lost) {
  auto is_lost = [&](int id) { return std::find(lost.begin(), lost.end(), id) != lost.end(); };
  const int active = ActiveLeader(s.LeaderId(), s.faults.leader_successors, lost);
  // Information flows j -> i when i senses j: a live vehicle reaches the
  // reference if it senses it or senses a live vehicle that does (fixed point).
  std::set<int> reached;
  if (active != 0) reached.insert(active);
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& [i, js] : s.graph.senses) {
      if (reached.count(i) || is_lost(i)) continue;
      if (std::any_of(js.begin(), js.end(),
                      [&](int j) { return reached.count(j) != 0 && !is_lost(j); })) {
        reached.insert(i);
        grew = true;
      }
    }
  }
  std::vector<int> cut_off;
  for (const VehicleSpec& v : s.vehicles)
    if (!is_lost(v.id) && !reached.count(v.id)) cut_off.push_back(v.id);
  std::sort(cut_off.begin(), cut_off.end());  // ascending, whatever the vehicles' order
  return cut_off;
}

std::vector<SinglePointOfFailure> SinglePointsOfFailure(const Scenario& s) {
  std::vector<SinglePointOfFailure> out;
  std::vector<VehicleSpec> sorted = s.vehicles;
  std::sort(sorted.begin(), sorted.end(),
            [](const VehicleSpec& a, const VehicleSpec& b) { return a.id < b.id; });
  for (const VehicleSpec& v : sorted) {
    std::vector<int> cut = CutOffFromReference(s, {v.id});
    if (!cut.empty()) out.push_back({v.id, std::move(cut)});
  }
  return out;
}

int Scenario::LeaderId() const {
  const auto it =
      std::find_if(vehicles.begin(), vehicles.end(), [](const VehicleSpec& v) { return v.leader; });
  if (it == vehicles.end()) throw std::logic_error("scenario '" + name + "' has no leader");
  return it->id;
}

std::vector<int> Scenario::Senses(int id) const {
  const auto it = graph.senses.find(id);
  return it == graph.senses.end() ? std::vector<int>{} : it->second;
}

bool Scenario::SensesReference(int id) const {
  return std::find(graph.reference.begin(), graph.reference.end(), id) != graph.reference.end();
}

std::uint64_t Scenario::Steps() const {
  const long long n = std::llround(duration_s * rates.control_hz);
  return n > 0 ? static_cast<std::uint64_t>(n) : 0;
}

}  // namespace shoal
