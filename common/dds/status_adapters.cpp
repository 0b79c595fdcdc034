// SPDX-License-Identifier: Apache-2.0
// The control-plane topics' adapters (status_adapters.hpp).
#include "dds/status_adapters.hpp"

#include <cstring>

namespace shoal::dds {
namespace {

/// Copies `s` into the NUL-terminated array `dst` of N bytes (N-1 characters).
template <std::size_t N>
ConvertStatus PutText(const std::string& s, char (&dst)[N]) noexcept {
  const std::size_t n = std::min(s.size(), N - 1);
  std::memcpy(dst, s.data(), n);
  dst[n] = '\0';
  return n < s.size() ? ConvertStatus::kTooManyElements : ConvertStatus::kOk;
}

/// The text of `src` up to its first NUL or its bound.
template <std::size_t N>
void GetText(const char (&src)[N], std::string& out) {
  out.assign(src, strnlen(src, N));
}

/// The first of two statuses that is not kOk.
ConvertStatus First(ConvertStatus a, ConvertStatus b) noexcept {
  return a != ConvertStatus::kOk ? a : b;
}

std::int64_t Stamp(double t_s, ConvertStatus& status) noexcept {
  bool ok = true;
  const std::int64_t ns = NsFromSeconds(t_s, ok);
  if (!ok) status = First(status, ConvertStatus::kBadTime);
  return ns;
}

/// An IDL enumerator as the domain enum of the same order, if it is one.
template <typename Domain, typename Wire>
bool GetEnum(Wire w, Domain last, Domain& out) noexcept {
  const auto v = static_cast<long long>(w);
  if (v < 0 || v > static_cast<long long>(last)) return false;
  out = static_cast<Domain>(v);
  return true;
}

shoal_ClockMode WireClock(ClockMode c) noexcept {
  return c == ClockMode::kRealtime ? shoal_CLOCK_REALTIME : shoal_CLOCK_LOCKSTEP;
}

}  // namespace

ConvertStatus ToIdl(const DroneStatusReport& s, shoal_DroneStatus& out) noexcept {
  ConvertStatus status = ConvertStatus::kOk;
  out.drone_id = s.drone_id;
  out.run_id = s.run_id;
  out.step = s.step;
  out.stamp_ns = Stamp(s.t_s, status);
  out.state = static_cast<shoal_DroneState>(s.state);
  out.incarnation = s.incarnation;
  out.ready_to_arm = s.ready_to_arm;
  return First(status, PutText(s.detail, out.detail));
}

ConvertStatus FromIdl(const shoal_DroneStatus& in, DroneStatusReport& out) {
  out.drone_id = in.drone_id;
  out.run_id = in.run_id;
  out.step = in.step;
  out.t_s = SecondsFromNs(in.stamp_ns);
  out.incarnation = in.incarnation;
  out.ready_to_arm = in.ready_to_arm;
  GetText(in.detail, out.detail);
  out.state = DroneState::kStarting;
  return GetEnum(in.state, DroneState::kDisarmed, out.state) ? ConvertStatus::kOk
                                                             : ConvertStatus::kOutOfRange;
}

ConvertStatus ToIdl(const PlantStatusReport& s, shoal_PlantStatus& out) noexcept {
  ConvertStatus status = ConvertStatus::kOk;
  out.run_id = s.run_id;
  out.step = s.step;
  out.stamp_ns = Stamp(s.t_s, status);
  out.state = static_cast<shoal_PlantState>(s.state);
  out.misses = static_cast<std::int32_t>(s.misses);
  out.lost_drones = static_cast<std::int32_t>(s.lost_drones);
  out.drones_ever_lost = static_cast<std::int32_t>(s.drones_ever_lost);
  out.latency_samples = s.latency_samples;
  out.latency_p50_us = s.latency_p50_us;
  out.latency_p99_us = s.latency_p99_us;
  out.latency_max_us = s.latency_max_us;
  out.late_commands = static_cast<std::int32_t>(s.late_commands);
  out.start_lateness_p99_us = s.start_lateness_p99_us;
  out.start_lateness_max_us = s.start_lateness_max_us;
  out.rejected_samples = static_cast<std::int32_t>(s.rejected_samples);
  out.realtime = s.clock == ClockMode::kRealtime;
  out.rate_factor = s.rate_factor;
  return First(status, PutText(s.detail, out.detail));
}

ConvertStatus FromIdl(const shoal_PlantStatus& in, PlantStatusReport& out) {
  out.run_id = in.run_id;
  out.step = in.step;
  out.t_s = SecondsFromNs(in.stamp_ns);
  out.misses = in.misses;
  out.lost_drones = in.lost_drones;
  out.drones_ever_lost = in.drones_ever_lost;
  out.latency_samples = in.latency_samples;
  out.latency_p50_us = in.latency_p50_us;
  out.latency_p99_us = in.latency_p99_us;
  out.latency_max_us = in.latency_max_us;
  out.late_commands = in.late_commands;
  out.start_lateness_p99_us = in.start_lateness_p99_us;
  out.start_lateness_max_us = in.start_lateness_max_us;
  out.rejected_samples = in.rejected_samples;
  out.clock = in.realtime ? ClockMode::kRealtime : ClockMode::kLockstep;
  out.rate_factor = in.rate_factor;
  GetText(in.detail, out.detail);
  out.state = PlantState::kIdle;
  return GetEnum(in.state, PlantState::kInterrupted, out.state) ? ConvertStatus::kOk
                                                                : ConvertStatus::kOutOfRange;
}

ConvertStatus ToIdl(const RunOrder& o, shoal_RunControl& out) noexcept {
  ConvertStatus status = ConvertStatus::kOk;
  out.run_id = o.run_id;
  out.step = o.step;
  out.stamp_ns = Stamp(o.t_s, status);
  out.command = static_cast<shoal_RunCommand>(o.command);
  out.clock = WireClock(o.clock);
  out.rate_factor = o.rate_factor;
  return First(status, PutText(o.scenario_path, out.scenario_path));
}

ConvertStatus FromIdl(const shoal_RunControl& in, RunOrder& out) {
  out.run_id = in.run_id;
  out.step = in.step;
  out.t_s = SecondsFromNs(in.stamp_ns);
  out.rate_factor = in.rate_factor;
  GetText(in.scenario_path, out.scenario_path);
  out.command = RunCommand::kConfigure;
  out.clock = ClockMode::kLockstep;
  const bool command_ok = GetEnum(in.command, RunCommand::kStop, out.command);
  const bool clock_ok = GetEnum(in.clock, ClockMode::kRealtime, out.clock);
  return command_ok && clock_ok ? ConvertStatus::kOk : ConvertStatus::kOutOfRange;
}

ConvertStatus ToIdl(const ArmOrder& a, shoal_ArmCommand& out) noexcept {
  ConvertStatus status = ConvertStatus::kOk;
  out.drone_id = a.drone_id;
  out.run_id = a.run_id;
  out.incarnation = a.incarnation;
  out.stamp_ns = Stamp(a.t_s, status);
  out.armed = a.armed;
  return First(status, PutText(a.reason, out.reason));
}

ConvertStatus FromIdl(const shoal_ArmCommand& in, ArmOrder& out) {
  out.drone_id = in.drone_id;
  out.run_id = in.run_id;
  out.incarnation = in.incarnation;
  out.t_s = SecondsFromNs(in.stamp_ns);
  out.armed = in.armed;
  GetText(in.reason, out.reason);
  return ConvertStatus::kOk;
}

ConvertStatus ToIdl(const RecorderProgress& r, shoal_RecorderStatus& out) noexcept {
  out.run_id = r.run_id;
  out.recorded_steps = r.recorded_steps;
  return ConvertStatus::kOk;
}

void FromIdl(const shoal_RecorderStatus& in, RecorderProgress& out) noexcept {
  out.run_id = in.run_id;
  out.recorded_steps = in.recorded_steps;
}

}  // namespace shoal::dds
