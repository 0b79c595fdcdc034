// SPDX-License-Identifier: Apache-2.0
// The per-step records' adapters (adapters.hpp): GroundTruth, ThrustCommand,
// AcousticOut, DroneTelemetry.
#include <algorithm>

#include "dds/adapters.hpp"

namespace shoal::dds {
namespace {

void Put3(double dst[3], const Vector3d& v) noexcept {
  dst[0] = v[0];
  dst[1] = v[1];
  dst[2] = v[2];
}

Vector3d Get3(const double src[3]) noexcept { return {src[0], src[1], src[2]}; }

double StepTime(std::uint64_t step, std::int64_t stamp_ns, double control_period_s) noexcept {
  return control_period_s > 0.0 ? static_cast<double>(step) * control_period_s
                                : SecondsFromNs(stamp_ns);
}

}  // namespace

ConvertStatus ToIdl(std::span<const TruthRecord> vehicles, std::uint64_t step, double t_s,
                    std::uint64_t run_id, shoal_GroundTruth& out) noexcept {
  ConvertStatus status = ConvertStatus::kOk;
  bool time_ok = true;
  out.run_id = run_id;
  out.step = step;
  out.stamp_ns = NsFromSeconds(t_s, time_ok);
  if (!time_ok) status = ConvertStatus::kBadTime;
  std::size_t n = vehicles.size();
  if (n > static_cast<std::size_t>(shoal_MAX_VEHICLES)) {
    n = shoal_MAX_VEHICLES;
    if (status == ConvertStatus::kOk) status = ConvertStatus::kTooManyElements;  // the first wins
  }
  shoal_VehicleTruth* v = ReserveSequence(out.vehicles, shoal_MAX_VEHICLES);
  if (v == nullptr) {
    out.vehicles._length = 0;
    return ConvertStatus::kNoMemory;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const TruthRecord& t = vehicles[i];
    v[i].id = t.id;
    v[i].x = t.state.eta[0];
    v[i].y = t.state.eta[1];
    v[i].psi = t.state.eta[2];
    v[i].u = t.state.nu[0];
    v[i].v = t.state.nu[1];
    v[i].r = t.state.nu[2];
    v[i].tau_x = t.tau_applied[0];
    v[i].tau_y = t.tau_applied[1];
    v[i].tau_n = t.tau_applied[2];
    v[i].z = t.state.z;
    v[i].phi = t.state.phi;
    v[i].theta = t.state.theta;
    v[i].w = t.state.w;
    v[i].tau_z = t.tau_applied_z;
  }
  out.vehicles._length = static_cast<std::uint32_t>(n);
  return status;
}

void FromIdl(const shoal_GroundTruth& in, std::vector<TruthRecord>& out) {
  out.resize(in.vehicles._length);
  for (std::uint32_t i = 0; i < in.vehicles._length; ++i) {
    const shoal_VehicleTruth& v = in.vehicles._buffer[i];
    TruthRecord& t = out[i];
    t.id = v.id;
    t.state.eta = Vector3d(v.x, v.y, v.psi);
    t.state.nu = Vector3d(v.u, v.v, v.r);
    t.state.z = v.z;
    t.state.phi = v.phi;
    t.state.theta = v.theta;
    t.state.w = v.w;
    t.tau_applied = Vector3d(v.tau_x, v.tau_y, v.tau_n);
    t.tau_applied_z = v.tau_z;
  }
}

ConvertStatus ToIdl(const ThrustCommand& c, std::int32_t drone_id, std::uint64_t run_id,
                    shoal_ThrustCommand& out) noexcept {
  bool time_ok = true;
  out.drone_id = drone_id;
  out.run_id = run_id;
  out.step = c.step;
  out.stamp_ns = NsFromSeconds(c.t_s, time_ok);
  out.tau_x = c.tau[0];
  out.tau_y = c.tau[1];
  out.tau_n = c.tau[2];
  out.tau_z = c.tau_z;
  out.valid = c.valid;
  out.measurement_stamp_ns = c.measurement_stamp_ns;
  out.acoustic_sent = c.acoustic_sent;
  return time_ok ? ConvertStatus::kOk : ConvertStatus::kBadTime;
}

void FromIdl(const shoal_ThrustCommand& in, double control_period_s, ThrustCommand& out) noexcept {
  out.step = in.step;
  out.t_s = StepTime(in.step, in.stamp_ns, control_period_s);
  out.tau = Vector3d(in.tau_x, in.tau_y, in.tau_n);
  out.tau_z = in.tau_z;
  out.valid = in.valid;
  out.measurement_stamp_ns = in.measurement_stamp_ns;
  out.acoustic_sent = in.acoustic_sent;
}

ConvertStatus ToIdl(const AcousticMessage& m, std::uint64_t step, std::int32_t drone_id,
                    std::uint64_t run_id, shoal_AcousticOut& out) noexcept {
  bool time_ok = true;
  out.drone_id = drone_id;
  out.run_id = run_id;
  out.step = step;
  out.sent_ns = NsFromSeconds(m.sent_s, time_ok);
  out.stamp_ns = out.sent_ns;
  out.formation_scale = m.formation_scale;
  return time_ok ? ConvertStatus::kOk : ConvertStatus::kBadTime;
}

void FromIdl(const shoal_AcousticOut& in, AcousticMessage& out) noexcept {
  out.from = in.drone_id;
  out.sent_s = SecondsFromNs(in.sent_ns);
  out.formation_scale = in.formation_scale;
}

ConvertStatus ToIdl(const TelemetryReport& r, std::int32_t drone_id, std::uint64_t run_id,
                    shoal_DroneTelemetry& out) noexcept {
  bool time_ok = true;
  const OnboardOutput& o = r.out;
  out.drone_id = drone_id;
  out.run_id = run_id;
  out.step = r.step;
  out.stamp_ns = NsFromSeconds(r.t_s, time_ok);
  Put3(out.tau, o.tau);
  Put3(out.u_c, o.terms.u_c);
  Put3(out.u_nn, o.terms.u_nn);
  Put3(out.u_r, o.terms.u_r);
  Put3(out.u_ca, o.terms.u_ca);
  Put3(out.u_oa, o.terms.u_oa);
  for (int k = 0; k < 6; ++k) out.e[k] = o.terms.e[k];
  out.c = o.terms.c;
  out.w_norm = o.terms.w_norm;
  out.s_robust = o.terms.s;
  out.formation_scale = o.formation_scale;
  out.detour_active = o.detour_active;
  out.mode = o.mode;
  out.oldest_observation_age_s = o.oldest_observation_age_s;
  out.measurements = r.measurements;
  out.foreign_measurements = r.foreign_measurements;
  out.rejected_samples = r.rejected_samples;
  out.neighbours_used = o.neighbours_used;
  out.tau_z = o.tau_z;
  out.e_z = o.e_z;
  out.delta[0] = o.delta.x();
  out.delta[1] = o.delta.y();
  out.delta_z = o.delta_z;
  return time_ok ? ConvertStatus::kOk : ConvertStatus::kBadTime;
}

void FromIdl(const shoal_DroneTelemetry& in, double control_period_s,
             TelemetryReport& out) noexcept {
  OnboardOutput& o = out.out;
  out.step = in.step;
  out.t_s = StepTime(in.step, in.stamp_ns, control_period_s);
  o.tau = Get3(in.tau);
  o.terms.tau = o.tau;
  o.terms.u_c = Get3(in.u_c);
  o.terms.u_nn = Get3(in.u_nn);
  o.terms.u_r = Get3(in.u_r);
  o.terms.u_ca = Get3(in.u_ca);
  o.terms.u_oa = Get3(in.u_oa);
  for (int k = 0; k < 6; ++k) o.terms.e[k] = in.e[k];
  o.terms.c = in.c;
  o.terms.w_norm = in.w_norm;
  o.terms.s = in.s_robust;
  o.formation_scale = in.formation_scale;
  o.detour_active = in.detour_active;
  o.mode = in.mode;
  o.oldest_observation_age_s = in.oldest_observation_age_s;
  o.neighbours_used = in.neighbours_used;
  o.tau_z = in.tau_z;
  o.e_z = in.e_z;
  o.delta = Vector2d(in.delta[0], in.delta[1]);
  o.delta_z = in.delta_z;
  out.measurements = in.measurements;
  out.foreign_measurements = in.foreign_measurements;
  out.rejected_samples = in.rejected_samples;
}

}  // namespace shoal::dds
