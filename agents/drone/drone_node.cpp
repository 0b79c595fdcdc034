#include "drone_node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstring>

#include "app/process.hpp"
#include "dds/adapters.hpp"
#include "scenario/onboard_config.hpp"
#include "scenario/scenario.hpp"

namespace shoal::app {
namespace {

constexpr dds_attach_t kMeasToken = 1;
constexpr dds_attach_t kRunControlToken = 2;

void Copy3(double dst[3], const Vector3d& v) {
  for (int k = 0; k < 3; ++k) dst[k] = v[k];
}

}  // namespace

DroneNode::DroneNode(const DroneOptions& o)
    : opt_(o),
      participant_(o.domain, nullptr, "shoal-drone/" + std::to_string(o.id),
                   o.security ? &*o.security : nullptr),
      t_meas_(participant_),
      t_cmd_(participant_),
      t_acoustic_(participant_),
      t_tel_(participant_),
      t_status_(participant_, dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth}),
      t_rc_(participant_),
      own_pub_(participant_, {dds::DronePartition(o.id)}),
      own_sub_(participant_, {dds::DronePartition(o.id)}),
      meas_(own_sub_, t_meas_),
      cmd_(own_pub_, t_cmd_),
      acoustic_(own_pub_, t_acoustic_),
      tel_(own_pub_, t_tel_),
      status_(own_pub_, t_status_),
      rc_(participant_, t_rc_),
      waitset_(participant_),
      meas_cond_(meas_),
      rc_cond_(rc_) {
  waitset_.Attach(meas_cond_, kMeasToken);
  waitset_.Attach(rc_cond_, kRunControlToken);
}

void DroneNode::Wake() {
  stop_ = true;
  waitset_.Wake();
}

void DroneNode::PublishStatus(shoal_DroneState state, const std::string& detail) {
  state_ = state;
  shoal_DroneStatus s{};
  s.drone_id = opt_.id;
  s.run_id = run_id_;
  s.step = last_step_;
  s.state = state;
  std::strncpy(s.detail, detail.c_str(), sizeof(s.detail) - 1);
  const dds_return_t rc = status_.Write(s);
  if (rc < 0) spdlog::warn("DroneStatus write failed: {}", dds::RetcodeText(rc));
}

bool DroneNode::Configure(const shoal_RunControl& rc) {
  run_id_ = rc.run_id;
  ctrl_.reset();
  acoustic_sent_ = 0;
  measurements_ = foreign_measurements_ = 0;
  try {
    const Scenario s = LoadScenario(rc.scenario_path);
    ctrl_.emplace(MakeOnboardConfig(s, opt_.id));
    control_period_s_ = s.ControlPeriod();
  } catch (const std::exception& e) {
    spdlog::error("run {:#x}: cannot configure: {}", run_id_, e.what());
    PublishStatus(shoal_DRONE_FAILSAFE, std::string("configure failed: ") + e.what());
    return false;
  }
  // Handshake: the plant must read our commands and the supervisor our
  // telemetry before the first step (volatile samples are otherwise lost).
  const auto timeout = std::chrono::duration<double>(opt_.match_timeout_s);
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout);
  // Both ends must have matched (discovery is not symmetric in time): a
  // reader that has not yet seen the writer drops what it sends.
  if (!cmd_.WaitForReaders(1, ns) || !acoustic_.WaitForReaders(1, ns) ||
      !tel_.WaitForReaders(1, ns) || !meas_.WaitForWriters(1, ns)) {
    spdlog::error("run {:#x}: plant or supervisor did not match within {} s", run_id_,
                  opt_.match_timeout_s);
    PublishStatus(shoal_DRONE_FAILSAFE, "plant or supervisor not found");
    return false;
  }
  spdlog::info("run {:#x}: configured from {} ({}), ready", run_id_, rc.scenario_path,
               ctrl_->config().leader ? "leader" : "follower");
  return true;
}

void DroneNode::OnRunControl(const shoal_RunControl& rc) {
  if (rc.run_id == 0) return;
  switch (rc.command) {
    case shoal_RUN_CONFIGURE: {
      if (rc.run_id == run_id_ && ctrl_) return;  // transient-local repeat
      if (state_ == shoal_DRONE_RUNNING) {
        if (rc.run_id != ignored_run_id_) {
          ignored_run_id_ = rc.run_id;
          spdlog::warn("run {:#x}: CONFIGURE ignored, still running run {:#x}", rc.run_id, run_id_);
        }
        return;
      }
      if (Configure(rc)) PublishStatus(shoal_DRONE_READY, "configured");
      break;
    }
    case shoal_RUN_START:
      if (rc.run_id == run_id_ && ctrl_ && state_ == shoal_DRONE_READY) {
        spdlog::info("run {:#x}: start", run_id_);
        PublishStatus(shoal_DRONE_RUNNING, "running");
      } else if (rc.run_id != run_id_ && state_ != shoal_DRONE_RUNNING) {
        // A run in progress (this process was restarted, or started late):
        // join it with the controller's initial adaptive state, from the
        // next measurement on.
        spdlog::info("run {:#x}: in progress, joining", rc.run_id);
        if (Configure(rc)) PublishStatus(shoal_DRONE_RUNNING, "joined the run in progress");
      }
      break;
    case shoal_RUN_STOP:
      if (rc.run_id == run_id_) {
        spdlog::info(
            "run {:#x}: stop after step {}: {} measurements used, {} for other drones "
            "ignored",
            run_id_, last_step_, measurements_, foreign_measurements_);
        PublishStatus(shoal_DRONE_DONE, "stopped by the supervisor");
        done_ = true;
      }
      break;
  }
}

bool DroneNode::OnMeasurement(const shoal_Measurement& wire) {
  if (wire.run_id != run_id_ || !ctrl_) return false;  // another run, or not configured
  if (wire.drone_id != opt_.id) {
    // The partition should make this impossible; never act on it.
    if (foreign_measurements_++ == 0) {
      spdlog::error("step {}: measurement for drone {} reached drone {}; ignored", wire.step,
                    wire.drone_id, opt_.id);
    }
    return false;
  }
  ++measurements_;
  const dds::ConvertStatus cs = dds::FromIdl(wire, control_period_s_, m_);
  if (cs != dds::ConvertStatus::kOk && invalid_inputs_++ % 1000 == 0) {
    spdlog::warn("measurement of step {} not fully converted (code {})", wire.step,
                 static_cast<int>(cs));
  }
  ctrl_->Step(m_, out_);
  last_step_ = wire.step;
  if ((out_.mode & kModeInvalidInput) && invalid_inputs_++ % 1000 == 0) {
    spdlog::warn("step {}: non-finite measurement, zero thrust", wire.step);
  }

  if (out_.send_acoustic) {
    shoal_AcousticOut a{};
    a.drone_id = opt_.id;
    a.run_id = run_id_;
    a.step = wire.step;
    a.stamp_ns = wire.stamp_ns;
    a.formation_scale = out_.acoustic.formation_scale;
    a.sent_ns = wire.stamp_ns;
    if (acoustic_.Write(a) >= 0) ++acoustic_sent_;
  }

  shoal_ThrustCommand c{};
  c.drone_id = opt_.id;
  c.run_id = run_id_;
  c.step = wire.step;
  c.stamp_ns = wire.stamp_ns;
  c.tau_x = out_.tau[0];
  c.tau_y = out_.tau[1];
  c.tau_n = out_.tau[2];
  c.valid = (out_.mode & kModeInvalidInput) == 0;
  c.measurement_stamp_ns = wire.stamp_ns;
  c.acoustic_sent = acoustic_sent_;
  const dds_return_t rc = cmd_.Write(c);
  if (rc < 0) spdlog::warn("step {}: command write failed: {}", wire.step, dds::RetcodeText(rc));

  shoal_DroneTelemetry t{};
  t.drone_id = opt_.id;
  t.run_id = run_id_;
  t.step = wire.step;
  t.stamp_ns = wire.stamp_ns;
  Copy3(t.tau, out_.tau);
  Copy3(t.u_c, out_.terms.u_c);
  Copy3(t.u_nn, out_.terms.u_nn);
  Copy3(t.u_r, out_.terms.u_r);
  Copy3(t.u_ca, out_.terms.u_ca);
  for (int k = 0; k < 6; ++k) t.e[k] = out_.terms.e[k];
  t.c = out_.terms.c;
  t.w_norm = out_.terms.w_norm;
  t.s_robust = out_.terms.s;
  t.formation_scale = out_.formation_scale;
  t.detour_active = out_.detour_active;
  t.mode = out_.mode;
  t.oldest_observation_age_s = out_.oldest_observation_age_s;
  t.measurements = measurements_;
  t.foreign_measurements = foreign_measurements_;
  tel_.Write(t);
  return true;
}

int DroneNode::Run() {
  PublishStatus(shoal_DRONE_STARTING, "waiting for run control");
  spdlog::info("drone {} up on domain {}, waiting for run control", opt_.id, opt_.domain);
  dds::Sample<shoal_RunControl> rc;
  dds::Sample<shoal_Measurement> m;
  std::array<dds_attach_t, 4> fired{};
  while (!done_ && !stop_) {
    const std::int32_t n = waitset_.Wait(std::chrono::milliseconds(500), fired);
    if (n < 0) {
      spdlog::error("waitset: {}", dds::RetcodeText(n));
      return 1;
    }
    while (rc_.TakeOne(rc) > 0) OnRunControl(*rc);
    while (!done_ && meas_.TakeOne(m) > 0) {
      if (OnMeasurement(*m)) last_measurement_ns_ = WallNs();
    }
    if (state_ == shoal_DRONE_RUNNING && !done_) {
      if (last_measurement_ns_ == 0) last_measurement_ns_ = WallNs();
      const double idle_s = static_cast<double>(WallNs() - last_measurement_ns_) * 1e-9;
      if (idle_s > opt_.idle_timeout_s) {
        spdlog::error(
            "run {:#x}: no measurement for {:.1f} s after step {}: plant or run gone, "
            "stopping",
            run_id_, idle_s, last_step_);
        PublishStatus(shoal_DRONE_FAILSAFE, "no measurement, plant gone?");
        return 1;
      }
    }
  }
  if (stop_ && !done_) {
    spdlog::info("signal: stopping");
    PublishStatus(shoal_DRONE_DONE, "interrupted");
    return 130;
  }
  return exit_code_;
}

}  // namespace shoal::app
