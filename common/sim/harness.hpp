// SPDX-License-Identifier: Apache-2.0
#pragma once
// The closed loop in one process: N on-board controllers against the plant's
// world, with the sampled-data structure of the distributed system (control
// at the control rate on sampled measurements, camera at its rate, RK4 at the
// integration step, zero-order hold of the command). Used by tests and by
// `shoal-sim`; the distributed lockstep run computes the same numbers.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "scenario/scenario.hpp"
#include "sim/telemetry.hpp"

namespace shoal {

struct HarnessOptions {
  std::string
      out_dir;  ///< run folder (telemetry.csv, events.log, summary.json, scene.json); empty: none
  /// Called every step with each drone's telemetry row (for tests).
  std::function<void(const TelemetryRow&)> on_row;
};

struct HarnessResult {
  nlohmann::json summary;  ///< with the verdict: "result", "reason", "failed_by"
  int code = 0;            ///< the verdict's exit status (0 ok, 3 failed)
};

/// Runs the scenario for duration_s. Throws std::runtime_error on I/O errors.
HarnessResult RunHarness(const Scenario& s, const HarnessOptions& opt = {});

/// Writes scene.json: the geometry a figure needs (obstacles, passages,
/// reference waypoints, formation offsets). Shared with the supervisor.
void WriteScene(const Scenario& s, const std::string& path);

/// Writes a JSON object to path (pretty), throwing std::runtime_error on failure.
void WriteJson(const nlohmann::json& j, const std::string& path);

}  // namespace shoal
