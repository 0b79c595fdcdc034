// SPDX-License-Identifier: Apache-2.0
// What the plant does about a drone whose command did not come
// (sim/command_watchdog.hpp): lockstep loses a drone after its misses in a
// row, realtime zeroes its thrust after a silence and never loses it.
#include "sim/command_watchdog.hpp"

#include <catch2/catch.hpp>

using namespace shoal;

TEST_CASE("watchdog, lockstep: the first miss is told, the third in a row loses the drone",
          "[watchdog]") {
  CommandWatchdog w({false, 0.01, 0.5, 3});
  CommandWatchdog::Outcome o = w.EndOfStep(false);
  CHECK(o.miss);
  CHECK(o.first_miss);
  CHECK_FALSE(o.lost);
  CHECK_FALSE(o.zero_thrust);  // the last command is held
  o = w.EndOfStep(false);
  CHECK(o.miss);
  CHECK_FALSE(o.first_miss);
  CHECK_FALSE(o.lost);
  o = w.EndOfStep(false);
  CHECK(o.lost);
  CHECK(o.misses_in_a_row == 3);
  // An answer ends the row: the next miss is a first again.
  o = w.EndOfStep(true);
  CHECK_FALSE(o.miss);
  CHECK(o.misses_in_a_row == 3);  // the row it ended
  CHECK(w.misses_in_a_row() == 0);
  CHECK(w.EndOfStep(false).first_miss);
}

TEST_CASE("watchdog, lockstep: a drone back after a loss counts again from zero", "[watchdog]") {
  CommandWatchdog w({false, 0.01, 0.5, 2});
  w.EndOfStep(false);
  CHECK(w.EndOfStep(false).lost);
  w.Back();
  CHECK(w.misses_in_a_row() == 0);
  const CommandWatchdog::Outcome o = w.EndOfStep(false);
  CHECK(o.first_miss);
  CHECK_FALSE(o.lost);
}

TEST_CASE("watchdog, realtime: zero thrust once silent for the time-out, never lost",
          "[watchdog]") {
  // 0.05 s period, 0.2 s time-out: the fourth miss in a row.
  CommandWatchdog w({true, 0.05, 0.2, 3});
  for (int k = 1; k <= 3; ++k) {
    const CommandWatchdog::Outcome o = w.EndOfStep(false);
    INFO("miss " << k);
    CHECK(o.miss);
    CHECK_FALSE(o.first_miss);  // realtime does not wait, nothing to tell per miss
    CHECK_FALSE(o.zero_thrust);
    CHECK_FALSE(o.lost);  // past lost_after_misses, and still not lost
  }
  CommandWatchdog::Outcome o = w.EndOfStep(false);
  CHECK(o.zero_thrust);
  CHECK(o.tell_timeout);
  CHECK(o.timeouts == 1);
  CHECK(o.silent_s == Approx(0.2));
  CHECK(w.timed_out());
  o = w.EndOfStep(false);  // still silent: zeroed once, not again
  CHECK_FALSE(o.zero_thrust);
  CHECK(o.timeouts == 1);
  o = w.EndOfStep(true);
  CHECK(o.answers_again);
  CHECK(o.misses_in_a_row == 5);
  CHECK_FALSE(w.timed_out());
  CHECK_FALSE(w.EndOfStep(true).answers_again);  // said once
}

TEST_CASE("watchdog, realtime: the first five time-outs are told, then every 100th", "[watchdog]") {
  CommandWatchdog w({true, 0.1, 0.1, 3});  // every miss after an answer times out
  int told = 0;
  for (int n = 1; n <= 200; ++n) {
    const CommandWatchdog::Outcome o = w.EndOfStep(false);
    REQUIRE(o.zero_thrust);
    REQUIRE(o.timeouts == n);
    if (o.tell_timeout) {
      ++told;
      CHECK((n <= CommandWatchdog::kToldTimeouts || n % 100 == 0));
    }
    const CommandWatchdog::Outcome back = w.EndOfStep(true);
    CHECK(back.answers_again == (n <= CommandWatchdog::kToldTimeouts));
  }
  CHECK(told == 7);  // 1-5, 100, 200
}
