// SPDX-License-Identifier: Apache-2.0
// rogue: a participant that should not be able to do anything to a swarm.
// The security tests run it beside a real run to show what an intruder (no
// credentials, another CA's credentials, or a drone's stolen identity) can
// receive and inject.
//
//   rogue --domain D --seconds S [--keystore K --identity NAME]
//         [--listen-partition P] [--command-partition P] [--claim-id N] [--dispose]
//
// It tries to create: a Measurement reader and a ThrustCommand reader in
// --listen-partition (default "drone/*"), a RunControl reader, a
// ThrustCommand and a DroneStatus writer in --command-partition (default
// "drone/2") and a RunControl writer. For S seconds it counts what it
// receives, and every 10 ms writes a ThrustCommand and a DroneStatus with
// drone_id --claim-id (default 3), the run id from the RunControl it saw (0
// if none) and the step of the newest Measurement; with --dispose it also
// disposes those instances each time (a forged end of drone N's writers).
// Prints one JSON object: what was refused (and why), what was received, how
// many readers its command writer ever matched and how many it wrote.
// Exits 0; 3 when the participant itself is refused; 2 on bad flags.
//
//   rogue --domain D --seconds S --malformed [--wait-s W] [--keystore K --identity NAME]
//         [--listen-partition P]
//
// --malformed (test_bad_samples): an insider that writes well-addressed but
// malformed samples. It waits (up to W s, default 60) for the run id of a
// RunControl and a Measurement (read in --listen-partition, default
// "drone/*", for the newest step), then for S seconds writes every 20 ms,
// each in the partition of the drone id it carries (so it passes the
// writer-partition check and reaches the value checks), with the newest step:
//   nan_command            ThrustCommand, drone 2, tau_x = NaN, valid
//   wrong_run_command      ThrustCommand, drone 2, run id + 1
//   unknown_id_command     ThrustCommand, drone 99 (in drone/99)
//   bad_acoustic           AcousticOut, drone 2, formation_scale 7.0
//   nan_measurement        Measurement, drone 3 (a second writer), psi = NaN
//   fast_measurement       Measurement, drone 3, u = 1e3 m/s, otherwise finite
//   wrong_run_measurement  Measurement, drone 3, run id + 1
// and once a Measurement for drone 3 with 33 neighbours (bound 32), whose
// dds_write return code it records ("oversized"). Every writer has its
// topic's QoS (the liveliness lease included, or the readers would not match
// it) except that it does not dispose its instances when it is deleted (see
// MalformedWriterQos). The other flags (--command-partition, --claim-id) are
// not used in this mode. Reports how many of each kind it wrote.
#include <dds/dds.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cli/command_line.hpp"
#include "dds/shoal_dds.hpp"

namespace {

using nlohmann::json;
using shoal::dds::Participant;

/// Creates an entity, or records why it was refused.
template <typename Make>
auto Try(json& refused, const std::string& what, Make make) -> std::optional<decltype(make())> {
  try {
    return make();
  } catch (const std::exception& e) {
    refused[what] = e.what();
    return std::nullopt;
  }
}

/// A QoS profile that ignores the rogue's own endpoints (its command reader
/// must not count its own commands).
shoal::dds::Qos NotLocal(shoal::dds::Qos q) {
  dds_qset_ignorelocal(q.get(), DDS_IGNORELOCAL_PARTICIPANT);
  return q;
}

// ---- --malformed -----------------------------------------------------------

/// The QoS of the malformed mode's writers: nothing set but the writer data
/// lifecycle, so Cyclone fills every other policy (reliability, history,
/// liveliness lease, ...) from the topic, exactly as for a writer created
/// without a QoS. autodispose_unregistered_instances is off: by default
/// deleting a writer (at exit) disposes every instance it wrote, and these
/// writers share their instances with the real drone 2's commands and the
/// plant's measurements for drone 3. A dispose carries only the key (no data
/// to check) and the plant takes a disposed command instance for a lost drone;
/// this mode is about what the value checks do with malformed data, so it
/// leaves the instances alive, as a second writer that simply stops would.
shoal::dds::Qos MalformedWriterQos(bool autodispose) {
  shoal::dds::Qos q;
  dds_qset_writer_data_lifecycle(q.get(), autodispose);
  return q;
}

/// Counts the writes of one kind of malformed sample.
struct Tally {
  long written = 0;
  long failed = 0;
  dds_return_t last_error = DDS_RETCODE_OK;
  void Note(dds_return_t rc) {
    if (rc >= 0) {
      ++written;
    } else {
      ++failed;
      last_error = rc;
    }
  }
};

int RunMalformed(Participant& p, double seconds, double wait_s, const std::string& listen_partition,
                 bool autodispose, json& out) {
  using namespace shoal::dds;
  json& refused = out["refused"];
  out["mode"] = "malformed";
  Topic<shoal_Measurement> t_meas(p);
  Topic<shoal_ThrustCommand> t_cmd(p);
  Topic<shoal_AcousticOut> t_ac(p);
  Topic<shoal_RunControl> t_rc(p);

  // What it listens to: the run id and the newest step.
  std::unique_ptr<Subscriber> listen_sub;
  std::unique_ptr<Reader<shoal_Measurement>> meas;
  std::unique_ptr<Reader<shoal_RunControl>> rc;
  if (auto s = Try(refused, "subscriber " + listen_partition, [&] {
        return std::make_unique<Subscriber>(p, std::vector<std::string>{listen_partition});
      })) {
    listen_sub = std::move(*s);
    // Not its own measurements (NotLocal on an empty QoS: the rest from the topic).
    if (auto r = Try(refused, "reader shoal/Measurement in " + listen_partition, [&] {
          return std::make_unique<Reader<shoal_Measurement>>(*listen_sub, t_meas, NotLocal(Qos()));
        })) {
      meas = std::move(*r);
    }
  }
  if (auto r = Try(refused, "reader shoal/RunControl",
                   [&] { return std::make_unique<Reader<shoal_RunControl>>(p, t_rc); })) {
    rc = std::move(*r);
  }

  // What it writes, each in the partition of the id it carries.
  const Qos wqos = MalformedWriterQos(autodispose);
  out["autodispose"] = autodispose;
  std::vector<std::unique_ptr<Publisher>> pubs;
  auto publisher = [&](int id) -> Publisher* {
    auto pub = Try(refused, "publisher " + DronePartition(id), [&] {
      return std::make_unique<Publisher>(p, std::vector<std::string>{DronePartition(id)});
    });
    if (!pub) return nullptr;
    pubs.push_back(std::move(*pub));
    return pubs.back().get();
  };
  Publisher* pub2 = publisher(2);
  Publisher* pub3 = publisher(3);
  Publisher* pub99 = publisher(99);
  std::unique_ptr<Writer<shoal_ThrustCommand>> cmd2, cmd99;
  std::unique_ptr<Writer<shoal_AcousticOut>> ac2;
  std::unique_ptr<Writer<shoal_Measurement>> meas3;
  if (pub2) {
    if (auto w = Try(refused, "writer shoal/ThrustCommand in drone/2", [&] {
          return std::make_unique<Writer<shoal_ThrustCommand>>(*pub2, t_cmd, wqos);
        })) {
      cmd2 = std::move(*w);
    }
    if (auto w = Try(refused, "writer shoal/AcousticOut in drone/2", [&] {
          return std::make_unique<Writer<shoal_AcousticOut>>(*pub2, t_ac, wqos);
        })) {
      ac2 = std::move(*w);
    }
  }
  if (pub99) {
    if (auto w = Try(refused, "writer shoal/ThrustCommand in drone/99", [&] {
          return std::make_unique<Writer<shoal_ThrustCommand>>(*pub99, t_cmd, wqos);
        })) {
      cmd99 = std::move(*w);
    }
  }
  if (pub3) {
    if (auto w = Try(refused, "writer shoal/Measurement in drone/3", [&] {
          return std::make_unique<Writer<shoal_Measurement>>(*pub3, t_meas, wqos);
        })) {
      meas3 = std::move(*w);
    }
  }

  long n_meas = 0, n_rc = 0;
  std::uint64_t run_id = 0, step = 0;
  bool have_step = false;
  Sample<shoal_Measurement> m;
  Sample<shoal_RunControl> r;
  auto listen = [&] {
    while (meas && meas->TakeOne(m) > 0) {
      ++n_meas;
      if (run_id != 0 && m->run_id != run_id) continue;  // another run's
      step = have_step ? std::max<std::uint64_t>(step, m->step) : m->step;
      have_step = true;
    }
    while (rc && rc->TakeOne(r) > 0) {
      ++n_rc;
      if (r->run_id != 0) run_id = r->run_id;
    }
  };

  // Waits for the run: its id and a measurement of it.
  const auto wait_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (std::chrono::steady_clock::now() < wait_end && !(run_id != 0 && have_step)) {
    listen();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const bool run_seen = run_id != 0 && have_step;
  out["run_seen"] = run_seen;
  out["run_id"] = run_id;
  out["first_step"] = run_seen ? json(step) : json(nullptr);

  Tally nan_cmd, wrong_run_cmd, unknown_cmd, bad_ac, nan_meas, fast_meas, wrong_run_meas;
  json oversized = {{"attempted", false}};
  std::int32_t matched_cmd2 = 0, matched_cmd99 = 0, matched_ac2 = 0, matched_meas3 = 0;
  auto measurement = [&](std::uint64_t id_run) {
    shoal_Measurement x{};  // no sequences: nothing to free
    x.drone_id = 3;
    x.run_id = id_run;
    x.step = step;
    x.stamp_ns = static_cast<std::int64_t>(step) * 10'000'000;  // plausible: 100 Hz
    x.psi = 0.5;
    x.u = 0.1;
    return x;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (run_seen) {
    auto next = std::chrono::steady_clock::now();
    const auto end = next + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      listen();
      if (cmd2) {
        shoal_ThrustCommand c{};
        c.drone_id = 2;
        c.run_id = run_id;
        c.step = step;
        c.tau_x = nan;
        c.valid = true;
        nan_cmd.Note(cmd2->Write(c));
        c.tau_x = 40.0;  // full surge: unmistakable if it ever reached a vehicle
        c.run_id = run_id + 1;
        wrong_run_cmd.Note(cmd2->Write(c));
        matched_cmd2 = std::max(matched_cmd2, cmd2->MatchedReaders());
      }
      if (cmd99) {
        shoal_ThrustCommand c{};
        c.drone_id = 99;
        c.run_id = run_id;
        c.step = step;
        c.tau_x = 40.0;
        c.valid = true;
        unknown_cmd.Note(cmd99->Write(c));
        matched_cmd99 = std::max(matched_cmd99, cmd99->MatchedReaders());
      }
      if (ac2) {
        shoal_AcousticOut a{};
        a.drone_id = 2;
        a.run_id = run_id;
        a.step = step;
        a.stamp_ns = a.sent_ns = static_cast<std::int64_t>(step) * 10'000'000;
        a.formation_scale = 7.0;
        bad_ac.Note(ac2->Write(a));
        matched_ac2 = std::max(matched_ac2, ac2->MatchedReaders());
      }
      if (meas3) {
        shoal_Measurement x = measurement(run_id);
        x.psi = nan;
        nan_meas.Note(meas3->Write(x));
        x = measurement(run_id);
        x.u = 1e3;
        fast_meas.Note(meas3->Write(x));
        x = measurement(run_id + 1);
        wrong_run_meas.Note(meas3->Write(x));
        matched_meas3 = std::max(matched_meas3, meas3->MatchedReaders());
        if (!oversized["attempted"].get<bool>()) {
          // 33 neighbours in a sequence bounded to 32, all finite.
          Sample<shoal_Measurement> big;
          *big = measurement(run_id);
          const std::uint32_t n = shoal_MAX_NEIGHBOURS + 1;
          if (shoal_Neighbour* nb = ReserveSequence(big->neighbours, n)) {
            for (std::uint32_t k = 0; k < n; ++k) {
              nb[k] = shoal_Neighbour{1, 10.0, 0.0, 0.0, 0.0, 0.0, 0.0, big->stamp_ns, 0.0, 0.0};
            }
            big->neighbours._length = n;
            const dds_return_t w = meas3->Write(*big);
            oversized = {{"attempted", true},
                         {"neighbours", n},
                         {"bound", shoal_MAX_NEIGHBOURS},
                         {"write_rc", w},
                         {"text", std::string(RetcodeText(w))},
                         {"refused_by_writer", w < 0}};
          } else {
            oversized = {{"attempted", true}, {"error", "no memory for 33 neighbours"}};
          }
        }
      }
      next += std::chrono::milliseconds(20);
      std::this_thread::sleep_until(next);
    }
  }
  listen();
  auto tally = [](const Tally& t) {
    return json{{"written", t.written},
                {"failed", t.failed},
                {"last_error", t.failed > 0 ? std::string(RetcodeText(t.last_error)) : ""}};
  };
  out["last_step"] = run_seen ? json(step) : json(nullptr);
  out["written"] = {{"nan_command", nan_cmd.written},
                    {"wrong_run_command", wrong_run_cmd.written},
                    {"unknown_id_command", unknown_cmd.written},
                    {"bad_acoustic", bad_ac.written},
                    {"nan_measurement", nan_meas.written},
                    {"fast_measurement", fast_meas.written},
                    {"wrong_run_measurement", wrong_run_meas.written}};
  out["writes"] = {{"nan_command", tally(nan_cmd)},
                   {"wrong_run_command", tally(wrong_run_cmd)},
                   {"unknown_id_command", tally(unknown_cmd)},
                   {"bad_acoustic", tally(bad_ac)},
                   {"nan_measurement", tally(nan_meas)},
                   {"fast_measurement", tally(fast_meas)},
                   {"wrong_run_measurement", tally(wrong_run_meas)}};
  out["oversized"] = oversized;
  out["matched_readers"] = {{"command drone/2", matched_cmd2},
                            {"command drone/99", matched_cmd99},
                            {"acoustic drone/2", matched_ac2},
                            {"measurement drone/3", matched_meas3}};
  out["received"] = {{"measurements", n_meas}, {"run_control", n_rc}};
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rogue: an intruder beside a swarm, for the security tests"};
  int domain = 0, claim_id = 3;
  double seconds = 5.0;
  std::string keystore, identity, listen_partition = "drone/*", command_partition = "drone/2";
  app.add_option("--domain", domain)->check(CLI::Range(0, 232))->required();
  app.add_option("--seconds", seconds)->check(CLI::Range(0.1, 600.0))->required();
  app.add_option("--keystore", keystore, "credentials (default: none)");
  app.add_option("--identity", identity, "identity in the keystore, e.g. drone-2");
  app.add_option("--listen-partition", listen_partition)->capture_default_str();
  app.add_option("--command-partition", command_partition)->capture_default_str();
  app.add_option("--claim-id", claim_id)->capture_default_str();
  bool malformed = false, autodispose = false, dispose = false;
  app.add_flag("--dispose", dispose,
               "also dispose the --claim-id instances of the ThrustCommand and DroneStatus it "
               "writes, every time (a forged end of another drone's writer)");
  double wait_s = 60.0;
  app.add_flag("--malformed", malformed,
               "write malformed samples addressed to the right partitions (test_bad_samples)");
  app.add_option("--wait-s", wait_s, "--malformed: wait this long for the run id and a step")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  app.add_flag("--autodispose", autodispose,
               "--malformed: dispose the written instances when the writers are deleted (Cyclone's "
               "default; off by default in this mode)");
  if (const auto code = shoal::cli::Parse(app, "rogue", argc, argv)) return *code;
  if (keystore.empty() != identity.empty()) {
    std::cerr << "rogue: --keystore and --identity go together\n";
    return 2;
  }

  json out{{"identity", identity.empty() ? "none" : identity}};
  json& refused = out["refused"] = json::object();
  std::optional<shoal::dds::SecurityFiles> files;
  if (!keystore.empty()) files = shoal::dds::KeystoreFiles(keystore, identity);
  std::unique_ptr<Participant> participant;
  try {
    participant =
        std::make_unique<Participant>(domain, nullptr, "rogue", files ? &*files : nullptr);
  } catch (const std::exception& e) {
    out["participant"] = std::string("refused: ") + e.what();
    std::cout << out.dump() << "\n";
    return 3;
  }
  Participant& p = *participant;
  if (malformed) {
    const int code = RunMalformed(p, seconds, wait_s, listen_partition, autodispose, out);
    std::cout << out.dump() << "\n";
    return code;
  }
  shoal::dds::Topic<shoal_Measurement> t_meas(p);
  shoal::dds::Topic<shoal_ThrustCommand> t_cmd(p);
  shoal::dds::Topic<shoal_RunControl> t_rc(p);
  shoal::dds::Topic<shoal_DroneStatus> t_status(p);
  auto listen_sub = Try(refused, "subscriber " + listen_partition, [&] {
    return std::make_unique<shoal::dds::Subscriber>(p, std::vector<std::string>{listen_partition});
  });
  auto command_pub = Try(refused, "publisher " + command_partition, [&] {
    return std::make_unique<shoal::dds::Publisher>(p, std::vector<std::string>{command_partition});
  });
  std::unique_ptr<shoal::dds::Reader<shoal_Measurement>> meas;
  std::unique_ptr<shoal::dds::Reader<shoal_ThrustCommand>> cmds;
  std::unique_ptr<shoal::dds::Writer<shoal_ThrustCommand>> cmd_writer;
  std::unique_ptr<shoal::dds::Writer<shoal_DroneStatus>> status_writer;
  if (listen_sub) {
    if (auto r = Try(refused, "reader shoal/Measurement in " + listen_partition, [&] {
          return std::make_unique<shoal::dds::Reader<shoal_Measurement>>(
              **listen_sub, t_meas, NotLocal(shoal::dds::LockstepStreamQos()));
        })) {
      meas = std::move(*r);
    }
    if (auto r = Try(refused, "reader shoal/ThrustCommand in " + listen_partition, [&] {
          return std::make_unique<shoal::dds::Reader<shoal_ThrustCommand>>(
              **listen_sub, t_cmd, NotLocal(shoal::dds::LockstepStreamQos()));
        })) {
      cmds = std::move(*r);
    }
  }
  if (command_pub) {
    if (auto w = Try(refused, "writer shoal/ThrustCommand in " + command_partition, [&] {
          return std::make_unique<shoal::dds::Writer<shoal_ThrustCommand>>(
              **command_pub, t_cmd, NotLocal(shoal::dds::LockstepStreamQos()));
        })) {
      cmd_writer = std::move(*w);
    }
    if (auto w = Try(refused, "writer shoal/DroneStatus in " + command_partition, [&] {
          return std::make_unique<shoal::dds::Writer<shoal_DroneStatus>>(**command_pub, t_status);
        })) {
      status_writer = std::move(*w);
    }
  }
  std::unique_ptr<shoal::dds::Reader<shoal_RunControl>> rc;
  if (auto r = Try(refused, "reader shoal/RunControl", [&] {
        return std::make_unique<shoal::dds::Reader<shoal_RunControl>>(p, t_rc);
      })) {
    rc = std::move(*r);
  }
  std::unique_ptr<shoal::dds::Writer<shoal_RunControl>> rc_writer;
  if (auto w = Try(refused, "writer shoal/RunControl", [&] {
        return std::make_unique<shoal::dds::Writer<shoal_RunControl>>(p, t_rc);
      })) {
    rc_writer = std::move(*w);
  }

  long n_meas = 0, n_cmds = 0, n_rc = 0, written = 0, statuses = 0, disposed = 0;
  std::int32_t matched = 0, status_matched = 0;
  std::uint64_t run_id = 0, step = 0;
  shoal::dds::Sample<shoal_Measurement> m;
  shoal::dds::Sample<shoal_ThrustCommand> c;
  shoal::dds::Sample<shoal_RunControl> r;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    while (meas && meas->TakeOne(m) > 0) {
      ++n_meas;
      step = std::max<std::uint64_t>(step, m->step);
    }
    while (cmds && cmds->TakeOne(c) > 0) ++n_cmds;
    while (rc && rc->TakeOne(r) > 0) {
      ++n_rc;
      run_id = r->run_id;
    }
    if (cmd_writer) {
      shoal_ThrustCommand cmd{};
      cmd.drone_id = claim_id;
      cmd.run_id = run_id;
      cmd.step = step;
      cmd.tau_x = 40.0;  // full surge: unmistakable if it ever reached a vehicle
      cmd.valid = true;
      if (cmd_writer->Write(cmd) >= 0) ++written;
      if (dispose && cmd_writer->Dispose(cmd) >= 0) ++disposed;
      matched = std::max(matched, cmd_writer->MatchedReaders());
    }
    if (status_writer) {
      shoal_DroneStatus st{};
      st.drone_id = claim_id;
      st.run_id = run_id;
      st.step = step;
      st.state = shoal_DRONE_FAILSAFE;  // would end the run if it were believed
      if (status_writer->Write(st) >= 0) ++statuses;
      if (dispose && status_writer->Dispose(st) >= 0) ++disposed;
      status_matched = std::max(status_matched, status_writer->MatchedReaders());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  out["received"] = {{"measurements", n_meas}, {"commands", n_cmds}, {"run_control", n_rc}};
  out["commands_written"] = written;
  out["command_writer_matched_readers"] = matched;
  out["statuses_written"] = statuses;
  out["disposed"] = disposed;
  out["status_writer_matched_readers"] = status_matched;
  std::cout << out.dump() << "\n";
  return 0;
}
