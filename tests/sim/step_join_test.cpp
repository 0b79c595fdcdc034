// SPDX-License-Identifier: Apache-2.0
// When the recorder may write a step (sim/step_join.hpp): a stream still
// arriving is waited for however old the step, a sample pushed out of its
// writer's history is given up once the stream is past it, a silent or lost
// drone is given up.
#include "sim/step_join.hpp"

#include <catch2/catch.hpp>
#include <cstdint>

using namespace shoal;

namespace {

constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kWait = 2 * kS;

}  // namespace

TEST_CASE("step join: nothing heard yet is waited for until the first wait has passed",
          "[step_join]") {
  StepJoin j(3, kWait);
  CHECK(j.first_wait_ns() == 4 * kWait);  // the default
  j.Start(10 * kS);
  CHECK(j.ExpectTruth(0, 10 * kS));
  CHECK(j.ExpectRow(0, 0, false, 10 * kS));
  CHECK(j.ExpectRow(2, 0, false, 18 * kS));  // exactly the first wait: still expected
  CHECK_FALSE(j.ExpectRow(2, 0, false, 18 * kS + 1));
  // Once heard, the plain wait applies.
  j.Telemetry(2, 0, 20 * kS);
  CHECK(j.ExpectRow(2, 1, false, 22 * kS));
  CHECK_FALSE(j.ExpectRow(2, 1, false, 22 * kS + 1));
  // A first wait shorter than the wait is raised to it.
  CHECK(StepJoin(1, kWait, 50, kS).first_wait_ns() == kWait);
  // The truth is never given up before a later step of it arrived: a plant
  // that only stalls is waited for.
  CHECK(j.ExpectTruth(0, 100 * kS));
}

TEST_CASE("step join: a replay still arriving is waited for, however old its steps",
          "[step_join]") {
  // A recorder attached at step 1500: the plant's replay came in one go, a
  // drone's replay trickles in over several seconds.
  StepJoin j(2, kWait);
  const std::int64_t t0 = 5 * kS;
  j.Start(t0);
  for (std::uint64_t k = 0; k <= 1500; ++k) j.Truth(k, t0);
  for (std::uint64_t k = 0; k <= 1500; ++k) j.Telemetry(0, k, t0);
  // Drone 1's samples arrive one second apart, ten of them.
  for (std::uint64_t k = 0; k < 10; ++k) {
    const std::int64_t now = t0 + static_cast<std::int64_t>(k) * kS;
    j.Telemetry(1, k, now);
    CHECK(j.ExpectRow(1, k + 1, false, now + kS));
  }
  const std::int64_t last = t0 + 9 * kS;
  CHECK(j.ExpectRow(1, 10, false, last + kWait));
  // Then it falls silent: given up after the wait.
  CHECK_FALSE(j.ExpectRow(1, 10, false, last + kWait + 1));
  // Drone 0 was heard at t0 only: given up too.
  CHECK_FALSE(j.ExpectRow(0, 1501, false, t0 + kWait + 1));
}

TEST_CASE(
    "step join: a sample pushed out of a writer's history is given up once the stream is "
    "past it by the slack",
    "[step_join]") {
  StepJoin j(1, kWait, 50);
  j.Start(0);
  CHECK(j.reorder_slack() == 50);
  for (std::uint64_t k = 0; k < 100; ++k) {
    if (k != 30) j.Telemetry(0, k, 0);
    if (k != 30) j.Truth(k, 0);
  }
  // Newest 99: step 49 and earlier are 50 behind; step 50 and later are not.
  CHECK_FALSE(j.ExpectRow(0, 30, false, 0));
  CHECK_FALSE(j.ExpectTruth(30, 0));
  CHECK(j.ExpectRow(0, 50, false, 0));
  CHECK(j.ExpectTruth(50, 0));
  CHECK(j.ExpectRow(0, 100, false, 0));  // not sent yet
  // A later truth and a silent plant: given up without the slack.
  CHECK_FALSE(j.ExpectTruth(60, kWait + 1));
  CHECK(j.ExpectTruth(99, kWait + 1) == true);  // the newest: nothing later came
  CHECK(j.ExpectTruth(100, kWait + 1) == true);
}

TEST_CASE("step join: samples in any order keep the newest, a late one does not rewind",
          "[step_join]") {
  StepJoin j(1, kWait, 10);
  j.Start(0);
  j.Telemetry(0, 40, 0);
  j.Telemetry(0, 5, kS);  // older, later
  CHECK_FALSE(j.ExpectRow(0, 30, false, kS));
  CHECK(j.ExpectRow(0, 31, false, kS));
  // The late sample counts as a sign of life.
  CHECK(j.ExpectRow(0, 41, false, kS + kWait));
}

TEST_CASE("step join: a lost drone and an unknown index are not waited for", "[step_join]") {
  StepJoin j(2, kWait);
  j.Start(0);
  j.Telemetry(1, 3, 0);
  CHECK_FALSE(j.ExpectRow(1, 4, true, 0));
  CHECK(j.ExpectRow(1, 4, false, 0));
  CHECK_FALSE(j.ExpectRow(2, 0, false, 0));
  j.Telemetry(7, 100, 0);  // ignored
  CHECK(j.ExpectRow(0, 0, false, 0));
}

TEST_CASE("step join: a start after a stream was heard does not reset its silence", "[step_join]") {
  StepJoin j(1, kWait);
  j.Telemetry(0, 0, 0);
  j.Start(10 * kS);
  CHECK_FALSE(j.ExpectRow(0, 1, false, 10 * kS));
}
