// SPDX-License-Identifier: Apache-2.0
// The replay's pacing (mcap/player.hpp): the run clock against an injected
// wall clock; play, pause, speed, seek and the end.
#include "mcap/player.hpp"

#include <catch2/catch.hpp>
#include <chrono>
#include <limits>
#include <stdexcept>

using shoal::mcap::Player;
using namespace std::chrono_literals;

namespace {

constexpr std::uint64_t kStart = 5'000'000'000;  // the first message's log time [ns]
constexpr std::uint64_t kEnd = 25'000'000'000;   // the last one's
constexpr std::uint64_t kSecond = 1'000'000'000;
const Player::TimePoint kT0 = Player::TimePoint{} + 1000s;  // an arbitrary wall time

}  // namespace

TEST_CASE("player: starts paused at the first message, which is due at once", "[player]") {
  Player p(kStart, kEnd);
  CHECK_FALSE(p.playing());
  CHECK(p.speed() == 1.0);
  CHECK(p.RunTime(kT0 + 1h) == kStart);
  CHECK(p.Due(kStart, kT0));
  CHECK_FALSE(p.Due(kStart + 1, kT0 + 1h));
  CHECK_FALSE(p.DueAt(kStart + 1));  // nothing falls due while paused
  REQUIRE(p.DueAt(kStart));
  CHECK(*p.DueAt(kStart) <= kT0);
}

TEST_CASE("player: playing, the run clock follows the wall clock", "[player]") {
  Player p(kStart, kEnd);
  p.Play(kT0);
  CHECK(p.playing());
  CHECK(p.RunTime(kT0) == kStart);
  CHECK(p.RunTime(kT0 + 1500ms) == kStart + 1'500'000'000);
  CHECK(p.Due(kStart + kSecond, kT0 + 1s));
  CHECK_FALSE(p.Due(kStart + kSecond + 1, kT0 + 1s));
  CHECK(p.DueAt(kStart + 2'500'000'000) == kT0 + 2500ms);
  p.Play(kT0 + 2s);  // playing already: no re-anchoring
  CHECK(p.RunTime(kT0 + 3s) == kStart + 3 * kSecond);
}

TEST_CASE("player: a pause holds the run clock, play resumes from there", "[player]") {
  Player p(kStart, kEnd);
  p.Play(kT0);
  p.Pause(kT0 + 1s);
  CHECK_FALSE(p.playing());
  CHECK(p.RunTime(kT0 + 10s) == kStart + kSecond);
  CHECK(p.Due(kStart + kSecond, kT0 + 10s));
  CHECK_FALSE(p.DueAt(kStart + kSecond + 1));
  p.Pause(kT0 + 20s);  // paused already: nothing moves
  p.Play(kT0 + 30s);
  CHECK(p.RunTime(kT0 + 32s) == kStart + 3 * kSecond);
  CHECK(p.DueAt(kStart + 4 * kSecond) == kT0 + 33s);
}

TEST_CASE("player: a speed change takes effect from the run time it finds", "[player]") {
  Player p(kStart, kEnd);
  p.Play(kT0);
  p.SetSpeed(2.0, kT0 + 1s);
  CHECK(p.speed() == 2.0);
  CHECK(p.RunTime(kT0 + 1s) == kStart + kSecond);  // no jump
  CHECK(p.RunTime(kT0 + 2s) == kStart + 3 * kSecond);
  CHECK(p.DueAt(kStart + 5 * kSecond) == kT0 + 3s);
  p.SetSpeed(0.25, kT0 + 2s);
  CHECK(p.RunTime(kT0 + 6s) == kStart + 4 * kSecond);
  p.Pause(kT0 + 6s);
  p.SetSpeed(10.0, kT0 + 7s);  // while paused: held, then faster
  CHECK(p.RunTime(kT0 + 8s) == kStart + 4 * kSecond);
  p.Play(kT0 + 8s);
  CHECK(p.RunTime(kT0 + 9s) == kStart + 14 * kSecond);
}

TEST_CASE("player: a speed that is not positive and finite is refused, naming it", "[player]") {
  Player p(kStart, kEnd);
  p.Play(kT0);
  CHECK_THROWS_WITH(p.SetSpeed(0.0, kT0), Catch::Contains("speed") && Catch::Contains("not 0"));
  CHECK_THROWS_WITH(p.SetSpeed(-1.5, kT0), Catch::Contains("not -1.5"));
  CHECK_THROWS_WITH(p.SetSpeed(std::numeric_limits<double>::quiet_NaN(), kT0),
                    Catch::Contains("not nan"));
  CHECK_THROWS_WITH(p.SetSpeed(std::numeric_limits<double>::infinity(), kT0),
                    Catch::Contains("not inf"));
  CHECK_THROWS_AS(p.SetSpeed(-0.0, kT0), std::invalid_argument);
  CHECK(p.speed() == 1.0);  // unchanged
  CHECK(p.RunTime(kT0 + 1s) == kStart + kSecond);
}

TEST_CASE("player: the run clock stops at the end, and seek stays within the run", "[player]") {
  Player p(kStart, kEnd);
  p.Play(kT0);
  CHECK_FALSE(p.Finished(kT0 + 19s));
  CHECK(p.RunTime(kT0 + 1h) == kEnd);
  CHECK(p.Finished(kT0 + 20s));
  CHECK(p.Due(kEnd, kT0 + 20s));
  CHECK_FALSE(p.DueAt(kEnd + 1));  // past the end: never
  p.Seek(kStart + 2 * kSecond, kT0 + 1h);
  CHECK(p.RunTime(kT0 + 1h + 1s) == kStart + 3 * kSecond);
  p.Seek(0, kT0);
  CHECK(p.RunTime(kT0) == kStart);
  p.Seek(kEnd * 2, kT0);
  CHECK(p.RunTime(kT0) == kEnd);
  CHECK_THROWS_WITH(Player(kEnd, kStart), Catch::Contains("before start"));
  Player single(kStart, kStart);  // one message, or all at one time
  CHECK(single.Due(kStart, kT0));
  CHECK(single.Finished(kT0));
}

TEST_CASE("player: DueAt is the first wall nanosecond at which Due holds, at any speed",
          "[player]") {
  for (const double speed : {0.1, 0.37, 1.0, 3.3, 7.77, 1000.0}) {
    CAPTURE(speed);
    Player p(kStart, kEnd);
    p.Play(kT0);
    p.SetSpeed(speed, kT0 + 1ms);  // anchored at a run time that is not round
    for (std::uint64_t t = kStart + 1'000'001; t < kEnd; t += 987'654'321) {
      CAPTURE(t);
      const auto at = p.DueAt(t);
      REQUIRE(at);
      CHECK(p.Due(t, *at));
      CHECK_FALSE(p.Due(t, *at - 1ns));
    }
  }
}

TEST_CASE("player: extreme speeds saturate instead of overflowing", "[player]") {
  Player fast(kStart, kEnd);
  fast.Play(kT0);
  fast.SetSpeed(1e300, kT0);
  CHECK(fast.RunTime(kT0 + 1ns) == kEnd);
  CHECK(fast.DueAt(kEnd) == kT0 + 1ns);
  Player slow(kStart, kEnd);
  slow.Play(kT0);
  slow.SetSpeed(1e-300, kT0);
  CHECK(slow.RunTime(kT0 + 24h) == kStart);
  CHECK(slow.DueAt(kStart + 1) == Player::TimePoint::max());
}
