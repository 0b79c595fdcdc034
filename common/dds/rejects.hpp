// SPDX-License-Identifier: Apache-2.0
#pragma once
// Received samples a process refuses at its edge, by reason, and the checks
// that decide it. A rejected sample never reaches the controller, the
// integrator or the recording; it is counted (telemetry, status, summary)
// and logged rate-limited: the first few of each reason, then every 1000th.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "control/measurement.hpp"
#include "shoal_idl.h"

namespace shoal::dds {

enum class Reject {
  kSender,      ///< written in another drone's partition than the id it carries
  kRunId,       ///< of another run than the one in progress
  kUnknownId,   ///< a drone id the run does not have
  kNonFinite,   ///< a NaN or infinite number
  kOutOfRange,  ///< a value outside what the field can mean
  kOversized,   ///< a sequence longer than its bound
};
inline constexpr int kRejectReasons = 6;

std::string_view RejectName(Reject reason);

class RejectCounts {
 public:
  /// Counts one sample; true when this one should be logged.
  bool Note(Reject reason) noexcept {
    const std::uint64_t n = ++counts_[static_cast<int>(reason)];
    return n <= 3 || n % 1000 == 0;
  }
  std::uint64_t count(Reject reason) const noexcept { return counts_[static_cast<int>(reason)]; }
  std::uint64_t total() const noexcept;
  /// "2 of another run, 1 non-finite"; "none" when nothing was rejected.
  std::string Text() const;
  void Clear() noexcept { counts_.fill(0); }

 private:
  std::array<std::uint64_t, kRejectReasons> counts_{};
};

/// Plausibility limits of received values (beyond them a sample is out of
/// range): far beyond what a vehicle of the models can do, so only garbage
/// is refused. The BlueROV-1 at full thrust under its linear damping reaches
/// 1.4 m/s of surge and 57 rad/s of yaw rate (an unstable controller does
/// spin it: 17 rad/s seen in a sweep with 200 ms camera delay).
inline constexpr double kMaxSpeedMps = 20.0;       ///< any velocity component
inline constexpr double kMaxYawRateRadps = 200.0;  ///< any yaw rate
inline constexpr double kMaxDistanceM = 1.0e6;     ///< any position

/// Why drone `self` must not use a converted measurement (nullopt: usable).
/// Non-finite own state, observation, fix or reference values; speeds, yaw
/// rates, distances or acoustic scales out of range; lost ids < 1.
std::optional<Reject> CheckMeasurement(const Measurement& m) noexcept;

/// Why the plant must not apply a command for `step` (nullopt: usable): a
/// non-finite thrust, or a step ahead of the plant's. Its size is not
/// checked: commands are saturated at the actuator limits.
std::optional<Reject> CheckCommand(const shoal_ThrustCommand& c, std::uint64_t step) noexcept;

/// Why the plant must not relay an acoustic message (nullopt: usable): a
/// non-finite or out-of-range formation scale, (0, 1].
std::optional<Reject> CheckAcoustic(const shoal_AcousticOut& a) noexcept;

/// Why the supervisor must not record a telemetry sample (nullopt: usable):
/// non-finite command or adaptive state, or a formation scale out of (0, 1].
std::optional<Reject> CheckTelemetry(const shoal_DroneTelemetry& t) noexcept;

/// Why the plant must not believe a recorder's progress (nullopt: usable):
/// it claims steps the plant has not yet published (`published` of them so
/// far), which would let the plant run ahead of a recorder that has them not.
std::optional<Reject> CheckRecorderStatus(const shoal_RecorderStatus& r,
                                          std::uint64_t published) noexcept;

}  // namespace shoal::dds
