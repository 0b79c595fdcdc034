// SPDX-License-Identifier: Apache-2.0
#pragma once
// Lockstep flow control against the recorder. A lockstep run is paced by its
// slowest process, not by the wall clock, and the recorder (the supervisor)
// is not in the loop: a recorder that stalls for a moment falls behind by
// thousands of steps, its socket drops what arrives meanwhile, and once the
// writers' recording history (2048 samples) has moved past a lost sample it
// can never be repaired. The recorder therefore says how far it has written
// (RecorderStatus), and the plant does not publish step k while the recorder
// is more than `window` steps behind it. Half the history leaves the other
// half for repairs.
//
// Pure bookkeeping; the plant does the waiting (and gives up after a
// wall-clock limit, so a recorder that is alive but stuck cannot hang a run).

#include <algorithm>
#include <cstdint>

#include "dds/qos.hpp"

namespace shoal::dds {

class RecorderWindow {
 public:
  static constexpr std::uint64_t kDefaultWindow = kDefaultRecordingDepth / 2;

  explicit RecorderWindow(std::uint64_t window = kDefaultWindow) noexcept
      : window_(std::max<std::uint64_t>(window, 1)) {}

  /// The recorder has written steps 0 .. recorded_steps-1 (a checked status
  /// of this run). Progress is monotone while the recorder is present; a
  /// recorder that appears (again) starts where it says.
  void Note(std::uint64_t recorded_steps) noexcept {
    if (present_ && recorded_steps <= recorded_) return;
    recorded_ = recorded_steps;
    present_ = true;
    given_up_ = false;  // it moves: worth waiting for again
  }

  /// The recorder is gone (its liveliness lost): nothing to wait for until
  /// it reports again.
  void Forget() noexcept { present_ = false; }

  /// The plant waited its limit and the recorder did not move: no waiting
  /// again until it does.
  void GiveUp() noexcept { given_up_ = true; }

  /// Whether the plant must hold step `k` back for the recorder.
  bool MustWait(std::uint64_t k) const noexcept {
    return present_ && !given_up_ && k >= recorded_ + window_;
  }

  bool present() const noexcept { return present_; }
  std::uint64_t recorded() const noexcept { return recorded_; }
  std::uint64_t window() const noexcept { return window_; }

 private:
  std::uint64_t window_;
  std::uint64_t recorded_ = 0;
  bool present_ = false;
  bool given_up_ = false;
};

}  // namespace shoal::dds
