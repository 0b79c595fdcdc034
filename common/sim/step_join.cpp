// SPDX-License-Identifier: Apache-2.0
#include "sim/step_join.hpp"

#include <algorithm>

namespace shoal {

StepJoin::StepJoin(std::size_t drones, std::int64_t wait_ns, std::uint64_t reorder_slack,
                   std::int64_t first_wait_ns)
    : wait_ns_(std::max<std::int64_t>(wait_ns, 0)),
      first_wait_ns_(std::max(first_wait_ns < 0 ? 4 * wait_ns_ : first_wait_ns, wait_ns_)),
      slack_(std::max<std::uint64_t>(reorder_slack, 1)),
      drones_(drones) {}

void StepJoin::Start(std::int64_t now_ns) noexcept {
  if (!truth_.heard) truth_.last_ns = now_ns;
  for (Stream& s : drones_) {
    if (!s.heard) s.last_ns = now_ns;
  }
}

void StepJoin::Note(Stream& s, std::uint64_t step, std::int64_t now_ns) noexcept {
  s.newest = s.heard ? std::max(s.newest, step) : step;
  s.heard = true;
  s.last_ns = std::max(s.last_ns, now_ns);
}

void StepJoin::Truth(std::uint64_t step, std::int64_t now_ns) noexcept {
  Note(truth_, step, now_ns);
}

void StepJoin::Telemetry(std::size_t drone, std::uint64_t step, std::int64_t now_ns) noexcept {
  if (drone < drones_.size()) Note(drones_[drone], step, now_ns);
}

bool StepJoin::Passed(const Stream& s, std::uint64_t step) const noexcept {
  return s.heard && s.newest >= step && s.newest - step >= slack_;
}

bool StepJoin::Silent(const Stream& s, std::int64_t now_ns) const noexcept {
  return now_ns - s.last_ns > (s.heard ? wait_ns_ : first_wait_ns_);
}

bool StepJoin::ExpectTruth(std::uint64_t step, std::int64_t now_ns) const noexcept {
  if (Passed(truth_, step)) return false;
  const bool later = truth_.heard && truth_.newest > step;
  return !(later && Silent(truth_, now_ns));
}

bool StepJoin::ExpectRow(std::size_t drone, std::uint64_t step, bool lost,
                         std::int64_t now_ns) const noexcept {
  if (drone >= drones_.size() || lost) return false;
  const Stream& s = drones_[drone];
  return !Passed(s, step) && !Silent(s, now_ns);
}

}  // namespace shoal
