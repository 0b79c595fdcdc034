// SPDX-License-Identifier: Apache-2.0
// The run's verdict (sim/verdict.hpp): which outcome, which reason, which
// machine-readable causes, for every branch of the policy.
#include "sim/verdict.hpp"

#include <catch2/catch.hpp>
#include <string>
#include <vector>

using namespace shoal;

namespace {

using Tags = std::vector<std::string>;

}  // namespace

TEST_CASE("verdict: a clean completed run is ok", "[verdict]") {
  const Verdict v = JudgeRun({});
  CHECK(v.code == 0);
  CHECK(v.result == "ok");
  CHECK(v.failed_by.empty());
}

TEST_CASE("verdict: an early end keeps its code and reason", "[verdict]") {
  VerdictInput in;
  in.code = 130;
  in.reason = "interrupted";
  in.collisions = 2;  // not judged: the run did not complete
  Verdict v = JudgeRun(in);
  CHECK(v.code == 130);
  CHECK(v.result == "interrupted");
  CHECK(v.reason == "interrupted");
  CHECK(v.failed_by == Tags{"ended"});
  in.code = 3;
  in.reason = "diverged at 12.00 s: a pair is 31.0 m off its desired distance (limit 30 m)";
  v = JudgeRun(in);
  CHECK(v.result == "failed");
  CHECK(v.reason == in.reason);
}

TEST_CASE("verdict: the flight's own failures, each named", "[verdict]") {
  VerdictInput in;
  in.below_d_in = "drones 4 and 5 came within 0.01 m of each other at 67.46 s (d_in 4.00 m)";
  Verdict v = JudgeRun(in);
  CHECK(v.code == 3);
  CHECK(v.result == "failed");
  CHECK(v.reason == in.below_d_in);
  CHECK(v.failed_by == Tags{"below_d_in"});

  in = {};
  in.unstable = "drone 2 yaw loop unstable: a limit cycle at the thrust limit";
  in.unstable_t_s = 5.0;
  v = JudgeRun(in);
  CHECK(v.result == "failed");
  CHECK(v.reason == "drone 2 yaw loop unstable: a limit cycle at the thrust limit from 5.0 s");
  CHECK(v.failed_by == Tags{"unstable"});

  in.collisions = 1;
  in.below_d_in = "drones 2 and 3 came within 0.40 m of each other at 6.66 s (d_in 4.00 m)";
  in.misses = 2;
  in.failsafes = 1;
  v = JudgeRun(in);
  CHECK(v.failed_by == Tags{"collision", "below_d_in", "unstable", "missed_commands", "failsafes"});
  CHECK_THAT(v.reason, Catch::StartsWith("1 collision(s), drones 2 and 3 came within 0.40 m"));
  CHECK_THAT(v.reason, Catch::EndsWith("2 missed command(s), 1 failsafe(s)"));
}

TEST_CASE("verdict: misses count in lockstep only", "[verdict]") {
  VerdictInput in;
  in.misses = 119;
  in.lockstep = false;  // realtime: a late command is held for a step
  CHECK(JudgeRun(in).result == "ok");
  in.lockstep = true;
  const Verdict v = JudgeRun(in);
  CHECK(v.result == "failed");
  CHECK(v.reason == "119 missed command(s)");
}

TEST_CASE("verdict: after a fault, degraded unless the flight failed", "[verdict]") {
  VerdictInput in;
  in.degraded = true;
  in.lost = {3};
  in.handovers = 1;
  in.leading = 2;
  in.misses = 40;  // follow from the fault
  in.failsafes = 2;
  Verdict v = JudgeRun(in);
  CHECK(v.code == 4);
  CHECK(v.result == "degraded");
  CHECK(v.reason == "completed degraded: drone(s) 3 lost, drone 2 led after a hand-over");
  CHECK(v.failed_by.empty());

  in.below_d_in = "drones 1 and 2 came within 3.10 m of each other at 80.00 s (d_in 4.00 m)";
  v = JudgeRun(in);
  CHECK(v.result == "failed");
  CHECK(v.reason == in.below_d_in + " after a fault");
  CHECK(v.failed_by == Tags{"below_d_in"});

  in.below_d_in.clear();
  in.cut_off = {4, 5};
  v = JudgeRun(in);
  CHECK(v.result == "failed");
  CHECK(v.reason == "drone(s) 4, 5 cut off from the reference after the loss of 3");
  CHECK(v.failed_by == Tags{"cut_off"});

  in = {};
  in.rejoins = 1;
  v = JudgeRun(in);
  CHECK(v.result == "degraded");
  CHECK(v.reason == "completed degraded: 1 drone(s) rejoined");
}

TEST_CASE("verdict: a recording with holes says so, whatever the result", "[verdict]") {
  VerdictInput in;
  in.reason = "completed";
  in.truth_gaps = 3;
  in.telemetry_gaps = 7;
  const Verdict v = JudgeRun(in);
  CHECK(v.result == "ok");
  CHECK(v.reason ==
        "completed; recording incomplete: 3 step(s) without truth, 7 row(s) without telemetry "
        "(metrics cover what arrived)");
}

TEST_CASE("verdict: a realtime yaw limit cycle on a late loop is the host's", "[verdict]") {
  VerdictInput in;
  in.reason = "completed";
  in.unstable = "drone 2 yaw loop unstable: a limit cycle at the thrust limit";
  in.unstable_t_s = 175.0;
  in.lockstep = false;
  in.commands_in_time = 0.64;
  Verdict v = JudgeRun(in);
  CHECK(v.result == "ok");
  CHECK(v.failed_by.empty());
  CHECK_THAT(v.reason, Catch::Contains("with only 64 % of the commands in time"));
  // The loop kept its timing: the law's, and a failure.
  in.commands_in_time = 0.97;
  v = JudgeRun(in);
  CHECK(v.result == "failed");
  CHECK(v.failed_by == Tags{"unstable"});
  // Lockstep has no host timing in the loop: always the law's.
  in.lockstep = true;
  in.commands_in_time = 0.5;
  CHECK(JudgeRun(in).result == "failed");
  // After a fault, the same: degraded, not failed, when the loop was late.
  in.lockstep = false;
  in.degraded = true;
  in.lost = {1};
  CHECK(JudgeRun(in).result == "degraded");
}
