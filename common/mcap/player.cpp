// SPDX-License-Identifier: Apache-2.0
#include "mcap/player.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace shoal::mcap {

Player::Player(std::uint64_t start_ns, std::uint64_t end_ns)
    : start_(start_ns), end_(end_ns), run_anchor_(start_ns) {
  if (end_ns < start_ns) {
    throw std::invalid_argument(
        fmt::format("replay: end {} ns is before start {} ns", end_ns, start_ns));
  }
}

void Player::Play(TimePoint now) {
  if (playing_) return;
  wall_anchor_ = now;
  playing_ = true;
}

void Player::Pause(TimePoint now) {
  if (!playing_) return;
  run_anchor_ = RunTime(now);
  wall_anchor_ = now;
  playing_ = false;
}

void Player::SetSpeed(double speed, TimePoint now) {
  if (!(speed > 0.0) || !std::isfinite(speed)) {
    throw std::invalid_argument(
        fmt::format("replay: speed must be a positive finite number, not {}", speed));
  }
  run_anchor_ = RunTime(now);
  wall_anchor_ = now;
  speed_ = speed;
}

void Player::Seek(std::uint64_t run_ns, TimePoint now) {
  run_anchor_ = std::clamp(run_ns, start_, end_);
  wall_anchor_ = now;
}

double Player::Advance(std::int64_t wall_ns) const {
  return std::floor(speed_ * static_cast<double>(wall_ns));
}

std::uint64_t Player::RunTime(TimePoint now) const {
  if (!playing_ || now <= wall_anchor_) return run_anchor_;
  const std::int64_t wall_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(now - wall_anchor_).count();
  const double advance = Advance(wall_ns);
  const auto left = end_ - run_anchor_;
  if (advance >= static_cast<double>(left)) return end_;  // also catches a huge speed
  return run_anchor_ + std::min(left, static_cast<std::uint64_t>(advance));
}

std::optional<Player::TimePoint> Player::DueAt(std::uint64_t t) const {
  if (t <= run_anchor_) return wall_anchor_;  // due since the last control
  if (!playing_ || t > end_) return std::nullopt;
  const std::uint64_t delta = t - run_anchor_;
  // The wall time left before the clock reaches t, saturated at the end of
  // time (a speed so small the wait does not fit).
  const double wait = std::ceil(static_cast<double>(delta) / speed_);
  const double room = static_cast<double>(TimePoint::max().time_since_epoch().count() -
                                          wall_anchor_.time_since_epoch().count());
  if (wait >= room) return TimePoint::max();
  auto wall_ns = static_cast<std::int64_t>(wait);
  // ceil(delta / speed) may round either way: step to the first nanosecond
  // at which RunTime reaches t (a step or two at most).
  const auto target = static_cast<double>(delta);
  while (Advance(wall_ns) < target) ++wall_ns;
  while (wall_ns > 1 && Advance(wall_ns - 1) >= target) --wall_ns;
  return wall_anchor_ +
         std::chrono::duration_cast<TimePoint::duration>(std::chrono::nanoseconds(wall_ns));
}

}  // namespace shoal::mcap
