#pragma once
// Conversions between the IDL Measurement (shoal_Measurement, the wire type)
// and the domain Measurement (shoal::Measurement, common/control), at the
// edge of a process. Control code never sees the IDL type (docs/contributing.md, "Layers").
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
// Neither function allocates once `out` holds sequence buffers of the full
// IDL bounds (ToIdl reserves them on its first call; a Sample<> or
// SampleBuffer<> frees them), and neither throws.

#include <cmath>
#include <cstdint>

#include "control/measurement.hpp"
#include "dds/sample.hpp"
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

}  // namespace shoal::dds
