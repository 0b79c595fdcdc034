// SPDX-License-Identifier: Apache-2.0
#pragma once
// Conditions and the waitset.

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <span>

#include "dds/entity.hpp"
#include "dds/participant.hpp"

namespace shoal::dds {

/// A condition set by the application. Trigger() may be called from any
/// thread (not from a signal handler: it takes a lock; see SignalWatcher).
class GuardCondition : public Entity {
 public:
  explicit GuardCondition(const Participant& participant);

  dds_return_t Trigger() noexcept { return dds_set_guardcondition(handle(), true); }
  dds_return_t Reset() noexcept { return dds_set_guardcondition(handle(), false); }
  /// Whether triggered (false on error).
  bool Triggered() const noexcept;
  /// Whether triggered, and resets it.
  bool TakeTriggered() noexcept;
};

/// Sample states that make a ReadCondition trigger: samples not yet read,
/// of any view and instance state. Level-triggered: it stays triggered while
/// such samples are in the reader, so take them (or read them: read samples
/// are no longer NOT_READ). Never use ANY sample state with read(): the
/// waitset would spin (docs/dds-notes.md).
inline constexpr std::uint32_t kNotReadMask =
    DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE;

/// Triggers while `reader` holds samples matching `mask`.
class ReadCondition : public Entity {
 public:
  explicit ReadCondition(const Entity& reader, std::uint32_t mask = kNotReadMask);
};

/// A waitset with a built-in wake-up guard condition.
///
/// Wake() (from any thread) makes a blocked Wait return at once with the
/// token kWakeToken among the triggered ones. The wake is sticky: every later
/// Wait returns at once until ClearWake(), so a shutdown request is never
/// lost between two waits. For Ctrl-C, call Wake() from a SignalWatcher.
class WaitSet : public Entity {
 public:
  /// Token reported for the wake-up guard condition.
  static constexpr dds_attach_t kWakeToken = -1;

  explicit WaitSet(const Participant& participant);

  /// Attaches a condition (ReadCondition, GuardCondition) or an entity (its
  /// status conditions) with a token reported when it triggers. Throws Error.
  void Attach(const Entity& condition, dds_attach_t token);
  /// Throws Error.
  void Detach(const Entity& condition);

  /// Blocks until at least one attached condition triggers or `timeout`
  /// passes. Returns the number of triggered conditions (0: timeout) or a
  /// negative code; the first min(result, triggered.size()) tokens are
  /// stored in `triggered`. Never throws.
  std::int32_t Wait(dds_duration_t timeout, std::span<dds_attach_t> triggered = {}) noexcept;
  std::int32_t Wait(std::chrono::nanoseconds timeout,
                    std::span<dds_attach_t> triggered = {}) noexcept {
    return Wait(static_cast<dds_duration_t>(timeout.count()), triggered);
  }
  /// Same, until the absolute time `deadline` (dds_time(): ns since the
  /// UNIX epoch, Cyclone's wall clock).
  std::int32_t WaitUntil(dds_time_t deadline, std::span<dds_attach_t> triggered = {}) noexcept;

  /// Wakes a blocked Wait (sticky, see above). Thread-safe, not
  /// async-signal-safe. Returns DDS_RETCODE_OK or a negative code.
  dds_return_t Wake() noexcept { return wake_.Trigger(); }
  /// Whether Wake() was called since the last ClearWake().
  bool WakeRequested() const noexcept { return wake_.Triggered(); }
  dds_return_t ClearWake() noexcept { return wake_.Reset(); }

 private:
  GuardCondition wake_;
};

}  // namespace shoal::dds
