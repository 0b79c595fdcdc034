// SPDX-License-Identifier: Apache-2.0
#pragma once
// The verdict of a run: ok, degraded, failed or interrupted, and why. Pulled
// out of the supervisor so the policy reads in one place and is tested.
//
// A run that ended early (code ≠ 0) keeps its code and reason. One that
// completed fails on a collision, a pair of drones closer than d_in (the band
// the avoidance term exists to keep clear: no collision yet, but no safe run
// either), a yaw loop that is unstable (a limit cycle at the thrust limit:
// the pair distances hide it, the vehicle does not), a missed command in
// lockstep or a failsafe. When drones were lost, restarted or came back
// after a stall, misses and failsafes follow from the fault: the run is
// degraded, unless a drone was cut off from the reference or one of the
// flight's own verdicts (collision, d_in, yaw) holds — then it failed.
// In realtime, a yaw limit cycle while the loop did not keep its timing
// (fewer than kLoopKeptTiming of the commands in time for their step) is the
// host's, not the law's: a busy machine at a high rate factor turns
// milliseconds of wall-clock lateness into tens of simulated milliseconds of
// loop delay, past the yaw loop's margin. The reason says so; it fails
// nothing (as realtime misses fail nothing).
// A recording with holes says so in the reason, whatever the result.

#include <string>
#include <vector>

namespace shoal {

struct VerdictInput {
  int code = 0;        ///< how the run ended: 0 completed, else the early end's exit code
  std::string reason;  ///< why it ended early ("completed" otherwise)
  // Faults seen during the run.
  bool degraded = false;  ///< drones lost (by the supervisor or the plant's count)
  int rejoins = 0, returns = 0, handovers = 0;
  int leading = 0;           ///< who led at the end
  std::vector<int> lost;     ///< drones lost, ascending
  std::vector<int> cut_off;  ///< drones cut off from the reference by those losses
  // The flight.
  int collisions = 0;
  std::string below_d_in;  ///< RunMetrics::below_d_in_reason(), "" when none
  std::string unstable;    ///< RunMetrics::unstable(), "" when none
  double unstable_t_s = 0.0;
  bool lockstep = true;
  long misses = 0;
  /// Realtime: share of the commands that reached the plant in time (1: all).
  double commands_in_time = 1.0;
  int failsafes = 0;
  // The recording.
  long truth_gaps = 0, telemetry_gaps = 0;
};

struct Verdict {
  int code = 0;  ///< exit status: 0 ok, 3 failed, 4 degraded, 130 interrupted, other early ends
  std::string result;  ///< "ok", "degraded", "failed" or "interrupted"
  std::string reason;
  /// What failed it, machine-readable: "ended" (an early end), "cut_off",
  /// "collision", "below_d_in", "unstable", "missed_commands", "failsafes".
  std::vector<std::string> failed_by;
};

/// Below this share of commands in time a realtime loop did not keep its
/// timing (a quiet machine keeps 99.5 % or more at rate 5; a loaded one 95 %).
inline constexpr double kLoopKeptTiming = 0.9;

Verdict JudgeRun(const VerdictInput& in);

}  // namespace shoal
