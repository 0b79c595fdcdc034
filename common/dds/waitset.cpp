// SPDX-License-Identifier: Apache-2.0
#include "dds/waitset.hpp"

#include <string>

namespace shoal::dds {

GuardCondition::GuardCondition(const Participant& participant)
    : Entity(dds_create_guardcondition(participant.handle()), "dds_create_guardcondition") {}

bool GuardCondition::Triggered() const noexcept {
  bool triggered = false;
  return dds_read_guardcondition(handle(), &triggered) == DDS_RETCODE_OK && triggered;
}

bool GuardCondition::TakeTriggered() noexcept {
  bool triggered = false;
  return dds_take_guardcondition(handle(), &triggered) == DDS_RETCODE_OK && triggered;
}

ReadCondition::ReadCondition(const Entity& reader, std::uint32_t mask)
    : Entity(dds_create_readcondition(reader.handle(), mask), "dds_create_readcondition") {}

WaitSet::WaitSet(const Participant& participant)
    : Entity(dds_create_waitset(participant.handle()), "dds_create_waitset"), wake_(participant) {
  Attach(wake_, kWakeToken);
}

void WaitSet::Attach(const Entity& condition, dds_attach_t token) {
  Check(dds_waitset_attach(handle(), condition.handle(), token),
        "dds_waitset_attach(token " + std::to_string(token) + ")");
}

void WaitSet::Detach(const Entity& condition) {
  Check(dds_waitset_detach(handle(), condition.handle()), "dds_waitset_detach");
}

std::int32_t WaitSet::Wait(dds_duration_t timeout, std::span<dds_attach_t> triggered) noexcept {
  return dds_waitset_wait(handle(), triggered.empty() ? nullptr : triggered.data(),
                          triggered.size(), timeout);
}

std::int32_t WaitSet::WaitUntil(dds_time_t deadline, std::span<dds_attach_t> triggered) noexcept {
  return dds_waitset_wait_until(handle(), triggered.empty() ? nullptr : triggered.data(),
                                triggered.size(), deadline);
}

}  // namespace shoal::dds
