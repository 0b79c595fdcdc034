// SPDX-License-Identifier: Apache-2.0
#include "sim/telemetry.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <iterator>
#include <limits>
#include <stdexcept>

namespace shoal {

const char* TelemetryWriter::Header() {
  return "t_s,step,id,x,y,psi,u,v,r,tau_x,tau_y,tau_n,tau_applied_x,tau_applied_y,"
         "tau_applied_n,u_c_x,u_c_y,u_c_n,u_nn_x,u_nn_y,u_nn_n,u_r_x,u_r_y,u_r_n,u_ca_x,u_ca_y,"
         "u_ca_n,e_x,e_y,e_psi,e_u,e_v,e_r,c,w_norm,s,formation_scale,detour,mode,"
         "observation_age_s,z,phi,theta,w,tau_z,tau_applied_z,e_z,u_oa_x,u_oa_y,u_oa_n,delta_x,"
         "delta_y,delta_z\n";
}

TelemetryWriter::TelemetryWriter(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) {
    throw std::runtime_error("cannot write telemetry file '" + path + "': " + std::strerror(errno));
  }
  std::fputs(Header(), f_);
}

TelemetryWriter::~TelemetryWriter() {
  if (f_) std::fclose(f_);
}

void TelemetryWriter::Flush() {
  if (f_) std::fflush(f_);
}

TelemetryRow TruthOnlyRow(std::uint64_t step, double t_s, int id, const VehicleState& truth,
                          const Vector3d& tau_applied, double tau_applied_z) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  TelemetryRow r;
  r.step = step;
  r.t_s = t_s;
  r.id = id;
  r.truth = truth;
  r.tau_applied = tau_applied;
  r.tau_applied_z = tau_applied_z;
  r.out.tau_z = r.out.e_z = kNan;
  ControlTerms& t = r.out.terms;
  r.out.tau = t.tau = t.u_c = t.u_nn = t.u_r = t.u_ca = t.u_oa = Vector3d::Constant(kNan);
  t.e = Vector6d::Constant(kNan);
  t.c = t.w_norm = t.s = kNan;
  r.out.formation_scale = kNan;
  r.out.delta = Vector2d::Constant(kNan);
  r.out.delta_z = kNan;
  r.out.oldest_observation_age_s = kNan;
  r.out.mode = kModeNoTelemetry;
  return r;
}

void TelemetryWriter::Write(const TelemetryRow& r) {
  fmt::memory_buffer b;
  auto it = std::back_inserter(b);
  auto v3 = [&it](const Vector3d& v) { fmt::format_to(it, ",{},{},{}", v[0], v[1], v[2]); };
  fmt::format_to(it, "{},{},{}", r.t_s, r.step, r.id);
  v3(r.truth.eta);
  v3(r.truth.nu);
  v3(r.out.tau);
  v3(r.tau_applied);
  v3(r.out.terms.u_c);
  v3(r.out.terms.u_nn);
  v3(r.out.terms.u_r);
  v3(r.out.terms.u_ca);
  for (int k = 0; k < 6; ++k) fmt::format_to(it, ",{}", r.out.terms.e[k]);
  fmt::format_to(it, ",{},{},{},{},{},{},{}", r.out.terms.c, r.out.terms.w_norm, r.out.terms.s,
                 r.out.formation_scale, r.out.detour_active ? 1 : 0, r.out.mode,
                 r.out.oldest_observation_age_s);
  fmt::format_to(it, ",{},{},{},{},{},{},{}", r.truth.z, r.truth.phi, r.truth.theta, r.truth.w,
                 r.out.tau_z, r.tau_applied_z, r.out.e_z);
  v3(r.out.terms.u_oa);
  fmt::format_to(it, ",{},{},{}\n", r.out.delta.x(), r.out.delta.y(), r.out.delta_z);
  std::fwrite(b.data(), 1, b.size(), f_);
}

}  // namespace shoal
