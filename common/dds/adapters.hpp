// SPDX-License-Identifier: Apache-2.0
#pragma once
// Conversions between the IDL types of the per-step topics (the wire types)
// and the domain types (shoal::Measurement and the rest, common/control), at
// the edge of a process: Measurement first, then the records below. Control code never sees the IDL
// type (docs/contributing.md, "Layers").
//
// Exactness:
// - Doubles are copied by assignment: bit-exact, NaN and infinities
//   included (rejecting non-finite input is the control law's job).
// - Time: the wire carries int64 nanoseconds of the run clock,
//     stamp_ns = llround(t_s * 1e9)          (NsFromSeconds)
//     t_s      = stamp_ns / 1e9              (SecondsFromNs)
//   which keeps t_s to the nanosecond but not to the last bit. So the
//   receiver does NOT use stamp_ns for the sample time: FromIdl sets
//     t_s = step * control_period_s
//   the same double the plant computed from the same step, and the control
//   math does not depend on rounding. Observation and message stamps
//   (neighbour stamp_s, acoustic sent_s) are not on the step grid and go
//   through SecondsFromNs (nanosecond resolution).
// - Drone id and run id are not part of the domain type: ToIdl takes them,
//   FromIdl ignores them (the reader's partition selects the drone; the
//   caller checks run_id).
//
// The Measurement pair does not allocate once `out` holds sequence buffers of
// the full IDL bounds (ToIdl reserves them on its first call; a Sample<> or
// SampleBuffer<> frees them), and neither throws; the same holds for the
// records below except FromIdl of a GroundTruth, which resizes its vector
// (only when the run has more vehicles than it held).

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "control/measurement.hpp"
#include "control/onboard_controller.hpp"
#include "dds/sample.hpp"
#include "model/vehicle_model.hpp"
#include "shoal_idl.h"

namespace shoal::dds {

static_assert(shoal_MAX_NEIGHBOURS == kMaxNeighbours, "IDL bound != domain capacity");
static_assert(shoal_MAX_OBSTACLES == kMaxObstacles, "IDL bound != domain capacity");
static_assert(shoal_MAX_ACOUSTIC == kMaxAcoustic, "IDL bound != domain capacity");
static_assert(shoal_MAX_LOST == kMaxLost, "IDL bound != domain capacity");

enum class ConvertStatus {
  kOk,
  kBadTime,          ///< a time was not finite or beyond +-292 years in ns (stamp written as 0)
  kTooManyElements,  ///< a count exceeded its capacity (truncated to the capacity)
  kNoMemory,         ///< a sequence buffer could not be allocated (sequence left empty)
  kOutOfRange,       ///< an enumerator outside its IDL enum (the field keeps its default)
};

/// stamp_ns = llround(t_s * 1e9); `ok` is cleared (and 0 returned) when t_s
/// is not finite or out of the int64 range.
inline std::int64_t NsFromSeconds(double t_s, bool& ok) noexcept {
  const double ns = t_s * 1e9;
  // 9.2e18 < 2^63: llround is defined on the whole accepted range.
  if (!std::isfinite(ns) || std::fabs(ns) > 9.2e18) {
    ok = false;
    return 0;
  }
  return std::llround(ns);
}

/// t_s = stamp_ns / 1e9 (correctly rounded division).
inline double SecondsFromNs(std::int64_t stamp_ns) noexcept {
  return static_cast<double>(stamp_ns) / 1e9;
}

/// Domain -> IDL, for the writer (the plant, or a sensor driver). Fills every
/// field of `out`; reuses its sequence buffers, reserving the full IDL bound
/// on first use (so `out` must be zero-initialised or owned by a Sample<>).
ConvertStatus ToIdl(const Measurement& m, std::int32_t drone_id, std::uint64_t run_id,
                    shoal_Measurement& out) noexcept;

/// IDL -> domain, for the drone. t_s = step * control_period_s when
/// control_period_s > 0 (see above), else SecondsFromNs(stamp_ns). Counts
/// beyond the domain capacities (only possible for a locally built sample;
/// the IDL bounds are enforced on the wire) are truncated.
ConvertStatus FromIdl(const shoal_Measurement& in, double control_period_s,
                      Measurement& out) noexcept;

// ---------------------------------------------------------------------------
// The per-step records: GroundTruth (plant -> recorders), ThrustCommand and
// AcousticOut (drone -> plant), DroneTelemetry (drone -> recorders). The same
// exactness rules: doubles by assignment, stamps in integer nanoseconds with
// the receiver's t_s taken from the step where the step grid applies.

/// One vehicle of the plant's GroundTruth.
struct TruthRecord {
  int id = 0;
  VehicleState state;
  Vector3d tau_applied = Vector3d::Zero();  ///< after saturation (X, Y, N), body frame
  double tau_applied_z = 0.0;               ///< heave force delivered (N; 6-DOF)
};

/// Domain -> IDL. More vehicles than the IDL bound are truncated to it
/// (kTooManyElements); a non-finite t_s is kBadTime (stamp 0).
ConvertStatus ToIdl(std::span<const TruthRecord> vehicles, std::uint64_t step, double t_s,
                    std::uint64_t run_id, shoal_GroundTruth& out) noexcept;
/// IDL -> domain: `out` gets one record per vehicle of the sample (resized:
/// allocates only when it grows).
void FromIdl(const shoal_GroundTruth& in, std::vector<TruthRecord>& out);

/// A drone's command for one step, as the plant applies it.
struct ThrustCommand {
  std::uint64_t step = 0;
  double t_s = 0.0;                       ///< when it was computed (the measurement's step time)
  Vector3d tau = Vector3d::Zero();        ///< before saturation, body frame (N, N, N·m)
  double tau_z = 0.0;                     ///< heave, before allocation (N; 6-DOF)
  bool valid = false;                     ///< false: zero thrust at once, tau not to be applied
  std::int64_t measurement_stamp_ns = 0;  ///< the answered Measurement's stamp (loop latency)
  std::uint32_t acoustic_sent = 0;        ///< AcousticOut messages written so far
};

ConvertStatus ToIdl(const ThrustCommand& c, std::int32_t drone_id, std::uint64_t run_id,
                    shoal_ThrustCommand& out) noexcept;
/// t_s = step * control_period_s when control_period_s > 0, else the stamp.
void FromIdl(const shoal_ThrustCommand& in, double control_period_s, ThrustCommand& out) noexcept;

/// AcousticOut: a message handed to the modem at step `step` (sent at t_s).
ConvertStatus ToIdl(const AcousticMessage& m, std::uint64_t step, std::int32_t drone_id,
                    std::uint64_t run_id, shoal_AcousticOut& out) noexcept;
/// from = the writer's drone_id; sent_s from sent_ns (nanosecond resolution).
void FromIdl(const shoal_AcousticOut& in, AcousticMessage& out) noexcept;

/// What a drone reports of one step (DroneTelemetry): the controller's output
/// as the shell sent it (tau and tau_z zero when it withheld thrust; the
/// shell's mode bits included), with the formation offset δ_i(t) its e_i was
/// measured against (out.delta, out.delta_z), and the shell's input counters.
struct TelemetryReport {
  std::uint64_t step = 0;
  double t_s = 0.0;
  OnboardOutput out;
  std::uint64_t measurements = 0;
  std::uint64_t foreign_measurements = 0;
  std::uint64_t rejected_samples = 0;
};

ConvertStatus ToIdl(const TelemetryReport& r, std::int32_t drone_id, std::uint64_t run_id,
                    shoal_DroneTelemetry& out) noexcept;
/// IDL -> domain. Fields the wire does not carry (acoustic, own-state age,
/// active leader) are left as they were; out.terms.tau = out.tau (the
/// command as sent).
void FromIdl(const shoal_DroneTelemetry& in, double control_period_s,
             TelemetryReport& out) noexcept;

}  // namespace shoal::dds
