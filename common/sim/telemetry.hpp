// SPDX-License-Identifier: Apache-2.0
#pragma once
// telemetry.csv: one row per control step and drone (docs/outputs.md,
// "telemetry.csv"). Numbers are written in the shortest form that reads back to the
// same double (fmt's default), so a file read back gives the exact doubles
// and two identical runs give identical files. (17 significant digits say the
// same, but printing them took a quarter of the supervisor's CPU.)

#include <cstdio>
#include <string>

#include "control/onboard_controller.hpp"
#include "model/vehicle_model.hpp"

namespace shoal {

/// Mode bit of a row written from the ground truth alone, because the drone's
/// telemetry for that step never arrived (a dead or lost drone): its
/// controller fields are NaN, its pose, velocity and applied thrust are real.
/// Set alone (the controller's own mode bits are unknown for that row).
inline constexpr int kModeNoTelemetry = 1 << 8;

struct TelemetryRow {
  std::uint64_t step = 0;
  double t_s = 0;
  int id = 0;
  VehicleState truth;
  Vector3d tau_applied = Vector3d::Zero();
  double tau_applied_z = 0.0;  ///< heave force the thrusters delivered (N; 6-DOF)
  OnboardOutput out;           ///< command, terms, e_i, c_i, ‖Ŵ_i‖, S_i, scale, mode, δ_i
};

/// The row of a step whose drone telemetry is missing (see kModeNoTelemetry).
TelemetryRow TruthOnlyRow(std::uint64_t step, double t_s, int id, const VehicleState& truth,
                          const Vector3d& tau_applied, double tau_applied_z = 0.0);

class TelemetryWriter {
 public:
  /// Opens (truncates) path; throws std::runtime_error naming the path.
  explicit TelemetryWriter(const std::string& path);
  ~TelemetryWriter();
  TelemetryWriter(const TelemetryWriter&) = delete;
  TelemetryWriter& operator=(const TelemetryWriter&) = delete;

  void Write(const TelemetryRow& row);
  /// Flushes to disk (also done by the destructor).
  void Flush();
  static const char* Header();

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
};

}  // namespace shoal
