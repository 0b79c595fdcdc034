// SPDX-License-Identifier: Apache-2.0
#pragma once
// When the recorder may write a step. A step of the recording joins the
// plant's ground truth with every drone's telemetry of one control step. They
// come on separate topics from separate processes, and any of them may be
// late (a busy host; the replay of the writers' histories to a recorder that
// has just attached, which takes seconds), lost for good (a sample pushed out
// of its writer's history before it was delivered) or never come (a dead
// drone). Rows are written in step order, so one missing sample holds the
// whole recording back: this policy says when waiting for it is over.
//
// A drone's row of step k is no longer expected when
//  - the drone is lost (its liveliness was lost), or
//  - its telemetry of step k + reorder_slack or later has arrived: a reliable
//    writer delivers in order, so step k will not come (a realtime drone
//    that was late skipped it, or it was pushed out of the writer's history;
//    the slack is a margin, not a need), or
//  - nothing came from the drone for `wait` (wall clock), or, for a drone
//    not heard yet, for `first_wait` from the start of the recording (a
//    recorder that attached matches the drones' writers one by one, and
//    their histories take a while to arrive).
// The truth of step k is no longer expected when the truth of step
// k + reorder_slack or later has arrived, or a later step's has and nothing
// came from the plant for `wait` (a plant that only stalls is waited for).
//
// A stream that is still arriving, however far behind, is waited for: the age
// of a step alone gives up nothing (a recorder that attaches takes the
// plant's replayed history in one go, while a drone's may still be on its
// way seconds later).
//
// Pure bookkeeping on the caller's clock; the caller keeps the samples.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace shoal {

class StepJoin {
 public:
  static constexpr std::uint64_t kDefaultReorderSlack = 50;

  /// `drones`: the rows of a step (scenario indices 0 .. drones-1); `wait_ns`:
  /// how long a silent stream is waited for (>= 0), `first_wait_ns` one not
  /// heard yet (at least wait_ns; default 4 × wait_ns); `reorder_slack` >= 1.
  /// Values out of range are raised to the bound.
  StepJoin(std::size_t drones, std::int64_t wait_ns,
           std::uint64_t reorder_slack = kDefaultReorderSlack, std::int64_t first_wait_ns = -1);

  /// The recording begins at `now_ns`: the silence of streams not heard yet
  /// counts from here.
  void Start(std::int64_t now_ns) noexcept;

  /// A sample arrived (any step, in any order). Out-of-range drones are
  /// ignored.
  void Truth(std::uint64_t step, std::int64_t now_ns) noexcept;
  void Telemetry(std::size_t drone, std::uint64_t step, std::int64_t now_ns) noexcept;

  /// Whether the truth of `step`, not arrived, may still come.
  bool ExpectTruth(std::uint64_t step, std::int64_t now_ns) const noexcept;
  /// Whether drone `drone`'s row of `step`, not arrived, may still come
  /// (`lost`: the drone's liveliness is lost). False for an unknown drone.
  bool ExpectRow(std::size_t drone, std::uint64_t step, bool lost,
                 std::int64_t now_ns) const noexcept;

  std::int64_t wait_ns() const noexcept { return wait_ns_; }
  std::int64_t first_wait_ns() const noexcept { return first_wait_ns_; }
  std::uint64_t reorder_slack() const noexcept { return slack_; }

 private:
  struct Stream {
    bool heard = false;
    std::uint64_t newest = 0;  // newest step arrived (when heard)
    std::int64_t last_ns = 0;  // when its last sample arrived (or the start)
  };
  static void Note(Stream& s, std::uint64_t step, std::int64_t now_ns) noexcept;
  bool Passed(const Stream& s, std::uint64_t step) const noexcept;
  bool Silent(const Stream& s, std::int64_t now_ns) const noexcept;

  std::int64_t wait_ns_;
  std::int64_t first_wait_ns_;
  std::uint64_t slack_;
  Stream truth_;
  std::vector<Stream> drones_;
};

}  // namespace shoal
