// rogue: a participant that should not be able to do anything to a swarm.
// The security tests run it beside a real run to show what an intruder (no
// credentials, another CA's credentials, or a drone's stolen identity) can
// receive and inject.
//
//   rogue --domain D --seconds S [--keystore K --identity NAME]
//         [--listen-partition P] [--command-partition P] [--claim-id N]
//
// It tries to create: a Measurement reader and a ThrustCommand reader in
// --listen-partition (default "drone/*"), a RunControl reader, a
// ThrustCommand and a DroneStatus writer in --command-partition (default
// "drone/2") and a RunControl writer. For S seconds it counts what it
// receives, and every 10 ms writes a ThrustCommand and a DroneStatus with
// drone_id --claim-id (default 3), the run id from the RunControl it saw (0
// if none) and the step of the newest Measurement.
// Prints one JSON object: what was refused (and why), what was received, how
// many readers its command writer ever matched and how many it wrote.
// Exits 0; 3 when the participant itself is refused; 2 on bad flags.
#include <CLI/CLI.hpp>
#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "dds/shoal_dds.hpp"

namespace {

using shoal::dds::Participant;
using nlohmann::json;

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
  CLI11_PARSE(app, argc, argv);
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
    participant = std::make_unique<Participant>(domain, nullptr, "rogue",
                                                files ? &*files : nullptr);
  } catch (const std::exception& e) {
    out["participant"] = std::string("refused: ") + e.what();
    std::cout << out.dump() << "\n";
    return 3;
  }
  Participant& p = *participant;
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

  long n_meas = 0, n_cmds = 0, n_rc = 0, written = 0, statuses = 0;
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
      matched = std::max(matched, cmd_writer->MatchedReaders());
    }
    if (status_writer) {
      shoal_DroneStatus st{};
      st.drone_id = claim_id;
      st.run_id = run_id;
      st.step = step;
      st.state = shoal_DRONE_FAILSAFE;  // would end the run if it were believed
      if (status_writer->Write(st) >= 0) ++statuses;
      status_matched = std::max(status_matched, status_writer->MatchedReaders());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  out["received"] = {{"measurements", n_meas}, {"commands", n_cmds}, {"run_control", n_rc}};
  out["commands_written"] = written;
  out["command_writer_matched_readers"] = matched;
  out["statuses_written"] = statuses;
  out["status_writer_matched_readers"] = status_matched;
  std::cout << out.dump() << "\n";
  return 0;
}
