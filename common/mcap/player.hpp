// SPDX-License-Identifier: Apache-2.0
#pragma once
// The pacing of a replay (shoal-view --replay): when each recorded message
// falls due on the wall clock. Pure bookkeeping: no threads, no I/O; the
// caller passes the wall clock's `now` (a steady_clock time point), so the
// logic is tested without sleeping.
//
// The run clock (the messages' log_time) advances `speed` run seconds per
// wall second while playing and stands still while paused:
//   run(now) = run_anchor + floor(speed * (now - wall_anchor))   playing
//   run(now) = run_anchor                                         paused
// held within [start, end] [ns]. Each control (Play, Pause, SetSpeed, Seek)
// re-anchors at the run time it finds, so the run clock never jumps but
// where Seek says. A message of log_time t is due once run(now) >= t.
//
// A replay loop: send every message with Due(t, now); then sleep until
// DueAt(next t) (or a control arrives); while paused DueAt is empty.

#include <chrono>
#include <cstdint>
#include <optional>

namespace shoal::mcap {

class Player {
 public:
  using Clock = std::chrono::steady_clock;
  using TimePoint = Clock::time_point;

  /// A replay of messages with log times in [start_ns, end_ns], paused at
  /// start_ns, speed 1. end_ns < start_ns is std::invalid_argument.
  Player(std::uint64_t start_ns, std::uint64_t end_ns);

  void Play(TimePoint now);
  void Pause(TimePoint now);
  /// Run seconds per wall second; > 0 and finite, else std::invalid_argument
  /// naming the value (and nothing changes).
  void SetSpeed(double speed, TimePoint now);
  /// Moves the run clock to run_ns (held within [start, end]).
  void Seek(std::uint64_t run_ns, TimePoint now);

  bool playing() const { return playing_; }
  double speed() const { return speed_; }
  std::uint64_t start() const { return start_; }
  std::uint64_t end() const { return end_; }

  /// The run time reached at `now` [ns].
  std::uint64_t RunTime(TimePoint now) const;
  /// True once the run clock has reached the end.
  bool Finished(TimePoint now) const { return RunTime(now) >= end_; }
  /// Whether a message of log time t [ns] is due at `now`.
  bool Due(std::uint64_t t, TimePoint now) const { return t <= RunTime(now); }
  /// The earliest wall time at which a message of log time t [ns] is due (a
  /// time already past when it is due); empty while paused before t, and
  /// for a t past the end.
  std::optional<TimePoint> DueAt(std::uint64_t t) const;

 private:
  /// Run nanoseconds covered in `wall_ns` wall nanoseconds of playing.
  double Advance(std::int64_t wall_ns) const;

  std::uint64_t start_, end_;
  std::uint64_t run_anchor_;
  TimePoint wall_anchor_{};
  double speed_ = 1.0;
  bool playing_ = false;
};

}  // namespace shoal::mcap
