// SPDX-License-Identifier: Apache-2.0
#include "sim/verdict.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace shoal {

Verdict JudgeRun(const VerdictInput& in) {
  Verdict v;
  v.code = in.code;
  v.reason = in.reason;
  if (in.code != 0) v.failed_by.push_back("ended");
  std::vector<std::string> why;
  const bool host_late = !in.lockstep && in.commands_in_time < kLoopKeptTiming;
  auto flight = [&](const char* suffix) {
    if (in.collisions > 0) {
      why.push_back(fmt::format("{} collision(s){}", in.collisions, suffix));
      v.failed_by.push_back("collision");
    }
    if (!in.below_d_in.empty()) {
      why.push_back(in.below_d_in + suffix);
      v.failed_by.push_back("below_d_in");
    }
    if (!in.unstable.empty() && !host_late) {
      why.push_back(fmt::format("{} from {:.1f} s{}", in.unstable, in.unstable_t_s, suffix));
      v.failed_by.push_back("unstable");
    }
  };
  const bool faults = in.degraded || in.rejoins > 0 || in.returns > 0;
  if (in.code == 0 && faults) {
    if (!in.cut_off.empty()) {
      why.push_back(fmt::format("drone(s) {} cut off from the reference after the loss of {}",
                                fmt::join(in.cut_off, ", "), fmt::join(in.lost, ", ")));
      v.failed_by.push_back("cut_off");
    }
    flight(" after a fault");
    if (!why.empty()) {
      v.code = 3;
      v.reason = fmt::format("{}", fmt::join(why, ", "));
    } else {
      v.code = 4;
      if (!in.lost.empty())
        why.push_back(fmt::format("drone(s) {} lost", fmt::join(in.lost, ", ")));
      if (in.handovers > 0)
        why.push_back(fmt::format("drone {} led after a hand-over", in.leading));
      if (in.rejoins > 0) why.push_back(fmt::format("{} drone(s) rejoined", in.rejoins));
      if (in.returns > 0) why.push_back(fmt::format("{} drone(s) back after a stall", in.returns));
      v.reason = fmt::format("completed degraded: {}", fmt::join(why, ", "));
    }
  } else if (in.code == 0) {
    flight("");
    if (in.lockstep && in.misses > 0) {
      why.push_back(fmt::format("{} missed command(s)", in.misses));
      v.failed_by.push_back("missed_commands");
    }
    if (in.failsafes > 0) {
      why.push_back(fmt::format("{} failsafe(s)", in.failsafes));
      v.failed_by.push_back("failsafes");
    }
    if (!why.empty()) {
      v.code = 3;
      v.reason = fmt::format("{}", fmt::join(why, ", "));
    }
  }
  if (!in.unstable.empty() && host_late) {
    v.reason += fmt::format(
        "; {} from {:.1f} s, with only {:.0f} % of the commands in time: the "
        "realtime loop did not keep its timing on this host",
        in.unstable, in.unstable_t_s, 100.0 * in.commands_in_time);
  }
  if (in.truth_gaps > 0 || in.telemetry_gaps > 0) {
    v.reason += fmt::format(
        "; recording incomplete: {} step(s) without truth, {} row(s) "
        "without telemetry (metrics cover what arrived)",
        in.truth_gaps, in.telemetry_gaps);
  }
  v.result = v.code == 0     ? "ok"
             : v.code == 4   ? "degraded"
             : v.code == 130 ? "interrupted"
                             : "failed";
  return v;
}

}  // namespace shoal
