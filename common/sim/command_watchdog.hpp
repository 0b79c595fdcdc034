// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the plant does about a drone whose command for a step did not come.
// The plant holds the last command (zero-order hold, as a vehicle's thruster
// driver does) and counts a miss; then the clocks differ:
//  - lockstep: the plant waited step_timeout_s for the answer. The first
//    miss in a row is told; `lost_after_misses` in a row and the drone is
//    lost (its thrust zero, no longer waited for).
//  - realtime: the loop does not wait, so a drone is never lost for its
//    misses (its liveliness says whether it is gone), but once it has been
//    silent for thrust_timeout_s its held command is dropped: zero thrust
//    until it answers again. Timeouts are counted per run; the first few
//    and then every 100th are told.
//
// Pure bookkeeping per drone; the plant applies the thrust and the loss.

namespace shoal {

struct CommandWatchdogConfig {
  bool realtime = false;
  double control_period_s = 0.01;
  double thrust_timeout_s = 0.5;  ///< realtime: silence before zero thrust (s)
  int lost_after_misses = 3;      ///< lockstep: misses in a row before the drone is lost
};

class CommandWatchdog {
 public:
  static constexpr int kToldTimeouts = 5;  ///< then every 100th

  /// The outcome of one step for one awaited drone.
  struct Outcome {
    bool miss = false;           ///< no command this step: count a miss, hold the last one
    bool first_miss = false;     ///< lockstep: the first of a row (tell it)
    bool zero_thrust = false;    ///< realtime: silent past the time-out, from now on
    bool tell_timeout = false;   ///< that time-out is one to tell
    bool lost = false;           ///< lockstep: too many in a row, the drone is lost
    bool answers_again = false;  ///< realtime: answered after one of the first time-outs (tell it)
    int misses_in_a_row = 0;     ///< including this one (before a reset by an answer)
    double silent_s = 0.0;       ///< misses_in_a_row × period
    int timeouts = 0;            ///< realtime time-outs in this run so far
  };

  explicit CommandWatchdog(const CommandWatchdogConfig& config = {}) noexcept : cfg_(config) {}

  /// The end of a step that waited for the drone: `answered` whether its
  /// command came.
  Outcome EndOfStep(bool answered) noexcept {
    Outcome o;
    if (answered) {
      o.answers_again = cfg_.realtime && timed_out_ && timeouts_ <= kToldTimeouts;
      o.misses_in_a_row = misses_;
      o.silent_s = misses_ * cfg_.control_period_s;
      misses_ = 0;
      timed_out_ = false;
      o.timeouts = timeouts_;
      return o;
    }
    o.miss = true;
    ++misses_;
    o.misses_in_a_row = misses_;
    o.silent_s = misses_ * cfg_.control_period_s;
    if (cfg_.realtime) {
      if (!timed_out_ && o.silent_s >= cfg_.thrust_timeout_s) {
        timed_out_ = true;
        o.zero_thrust = true;
        ++timeouts_;
        o.tell_timeout = timeouts_ <= kToldTimeouts || timeouts_ % 100 == 0;
      }
    } else if (misses_ >= cfg_.lost_after_misses) {
      o.lost = true;
    } else {
      o.first_miss = misses_ == 1;
    }
    o.timeouts = timeouts_;
    return o;
  }

  /// The drone is back after a loss: its count starts again (the run's
  /// time-outs are kept).
  void Back() noexcept { misses_ = 0; }

  int misses_in_a_row() const noexcept { return misses_; }
  int timeouts() const noexcept { return timeouts_; }
  bool timed_out() const noexcept { return timed_out_; }

 private:
  CommandWatchdogConfig cfg_;
  int misses_ = 0;
  bool timed_out_ = false;
  int timeouts_ = 0;
};

}  // namespace shoal
