// SPDX-License-Identifier: Apache-2.0
#pragma once
// Conversions of the control-plane topics (DroneStatus, PlantStatus,
// RunControl, ArmCommand, RecorderStatus) between their IDL types and the
// domain types of sim/run_status.hpp. The rules of adapters.hpp hold: times
// as int64 nanoseconds of the run clock (t_s = stamp_ns / 1e9), doubles by
// assignment, nothing thrown.
//
// Strings: ToIdl copies at most the IDL bound (64, 128 or 256 characters)
// and says kTooManyElements when it had to cut (a caller for which the whole
// string matters, such as a scenario path, refuses to send it); FromIdl reads
// up to the first NUL or the bound, whichever comes first, so an
// unterminated array from a foreign writer cannot be read past its end.
// Enums: FromIdl of a value outside the IDL enum says kOutOfRange and leaves
// the field at its default (a sample to be rejected by the caller).

#include "dds/adapters.hpp"
#include "sim/run_status.hpp"

namespace shoal::dds {

ConvertStatus ToIdl(const DroneStatusReport& s, shoal_DroneStatus& out) noexcept;
ConvertStatus FromIdl(const shoal_DroneStatus& in, DroneStatusReport& out);

ConvertStatus ToIdl(const PlantStatusReport& s, shoal_PlantStatus& out) noexcept;
ConvertStatus FromIdl(const shoal_PlantStatus& in, PlantStatusReport& out);

ConvertStatus ToIdl(const RunOrder& o, shoal_RunControl& out) noexcept;
ConvertStatus FromIdl(const shoal_RunControl& in, RunOrder& out);

ConvertStatus ToIdl(const ArmOrder& a, shoal_ArmCommand& out) noexcept;
ConvertStatus FromIdl(const shoal_ArmCommand& in, ArmOrder& out);

ConvertStatus ToIdl(const RecorderProgress& r, shoal_RecorderStatus& out) noexcept;
void FromIdl(const shoal_RecorderStatus& in, RecorderProgress& out) noexcept;

}  // namespace shoal::dds
