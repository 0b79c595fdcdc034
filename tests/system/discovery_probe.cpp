// SPDX-License-Identifier: Apache-2.0
// discovery_probe: lists, from DDS discovery alone, every reader and writer
// the shoal processes on a domain create, with the process that owns it (the
// participant's USER_DATA identity, e.g. "shoal-drone/2"), its topic and its
// partitions. The system tests use it to check what a drone process can
// receive without trusting anything the drone says about itself.
//
//   discovery_probe --domain D --expect N [--timeout-s T]
//
// Waits until N participants with a "shoal-" identity have appeared and all of
// them have left again (the run is over), then prints one JSON object per
// line for every endpoint and exits 0. Exits 1 (with a message on stderr) when
// that does not happen within the timeout, 2 on bad flags.
#include <dds/dds.h>

#include <CLI/CLI.hpp>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cli/command_line.hpp"
#include "dds/shoal_dds.hpp"

namespace {

using Guid = std::array<unsigned char, 16>;

Guid ToGuid(const dds_guid_t& g) {
  Guid out{};
  std::memcpy(out.data(), g.v, out.size());
  return out;
}

struct ParticipantInfo {
  std::string identity;
  bool alive = true;
};

struct EndpointInfo {
  Guid participant{};
  std::string kind, topic;
  std::vector<std::string> partitions;
};

std::vector<std::string> Partitions(const dds_qos_t* qos) {
  std::vector<std::string> out;
  uint32_t n = 0;
  char** ps = nullptr;
  if (qos != nullptr && dds_qget_partition(qos, &n, &ps)) {
    for (uint32_t i = 0; i < n; ++i) {
      out.emplace_back(ps[i]);
      dds_free(ps[i]);
    }
    dds_free(ps);
  }
  if (out.empty()) out.emplace_back("");  // the default partition
  return out;
}

class Probe {
 public:
  explicit Probe(dds_domainid_t domain)
      : participant_(domain),
        participants_reader_(dds_create_reader(participant_.handle(),
                                               DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr),
                             "dds_create_reader(DCPSParticipant)"),
        subscriptions_(dds_create_reader(participant_.handle(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION,
                                         nullptr, nullptr),
                       "dds_create_reader(DCPSSubscription)"),
        publications_(dds_create_reader(participant_.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION,
                                        nullptr, nullptr),
                      "dds_create_reader(DCPSPublication)") {
    dds_guid_t own;
    shoal::dds::Check(dds_get_guid(participant_.handle(), &own), "dds_get_guid");
    own_ = ToGuid(own);
  }

  void Poll() {
    TakeParticipants();
    TakeEndpoints(subscriptions_.handle(), "reader");
    TakeEndpoints(publications_.handle(), "writer");
  }

  int Seen() const {
    int n = 0;
    for (const auto& [guid, p] : by_guid_) n += p.identity.rfind("shoal-", 0) == 0;
    return n;
  }
  int Alive() const {
    int n = 0;
    for (const auto& [guid, p] : by_guid_) n += p.identity.rfind("shoal-", 0) == 0 && p.alive;
    return n;
  }

  void Print() const {
    for (const auto& [key, e] : endpoints_) {
      auto it = by_guid_.find(e.participant);
      if (it == by_guid_.end() || it->second.identity.rfind("shoal-", 0) != 0) continue;
      nlohmann::json j = {{"participant", it->second.identity},
                          {"kind", e.kind},
                          {"topic", e.topic},
                          {"partitions", e.partitions}};
      std::cout << j.dump() << "\n";
    }
    std::cout.flush();
  }

 private:
  static constexpr int kBatch = 64;

  void TakeParticipants() {
    void* buf[kBatch] = {};
    dds_sample_info_t info[kBatch];
    for (;;) {
      const dds_return_t n = dds_take(participants_reader_.handle(), buf, info, kBatch, kBatch);
      if (n <= 0) break;
      for (int i = 0; i < n; ++i) {
        const auto* s = static_cast<const dds_builtintopic_participant_t*>(buf[i]);
        if (info[i].valid_data) {
          const Guid g = ToGuid(s->key);
          if (g == own_) continue;
          void* data = nullptr;
          size_t size = 0;
          std::string identity;
          if (dds_qget_userdata(s->qos, &data, &size) && data != nullptr) {
            identity.assign(static_cast<const char*>(data), size);
            dds_free(data);
          }
          by_handle_[info[i].instance_handle] = g;
          by_guid_[g].identity = identity;
          by_guid_[g].alive = true;
        }
        if (info[i].instance_state != DDS_IST_ALIVE) {
          auto it = by_handle_.find(info[i].instance_handle);
          if (it != by_handle_.end()) by_guid_[it->second].alive = false;
        }
      }
      dds_return_loan(participants_reader_.handle(), buf, n);
      if (n < kBatch) break;
    }
  }

  void TakeEndpoints(dds_entity_t reader, const char* kind) {
    void* buf[kBatch] = {};
    dds_sample_info_t info[kBatch];
    for (;;) {
      const dds_return_t n = dds_take(reader, buf, info, kBatch, kBatch);
      if (n <= 0) break;
      for (int i = 0; i < n; ++i) {
        if (!info[i].valid_data) continue;
        const auto* s = static_cast<const dds_builtintopic_endpoint_t*>(buf[i]);
        EndpointInfo e;
        e.participant = ToGuid(s->participant_key);
        if (e.participant == own_) continue;
        e.kind = kind;
        e.topic = s->topic_name != nullptr ? s->topic_name : "";
        e.partitions = Partitions(s->qos);
        endpoints_[ToGuid(s->key)] = std::move(e);
      }
      dds_return_loan(reader, buf, n);
      if (n < kBatch) break;
    }
  }

  shoal::dds::Participant participant_;
  shoal::dds::Entity participants_reader_, subscriptions_, publications_;
  Guid own_{};
  std::map<dds_instance_handle_t, Guid> by_handle_;
  std::map<Guid, ParticipantInfo> by_guid_;
  std::map<Guid, EndpointInfo> endpoints_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "discovery_probe: every endpoint of the shoal processes on a domain, from discovery"};
  int domain = 0, expect = 1;
  double timeout_s = 60.0;
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232))->required();
  app.add_option("--expect", expect, "number of shoal participants to wait for")
      ->check(CLI::Range(1, 1000))
      ->required();
  app.add_option("--timeout-s", timeout_s, "give up after this long")
      ->check(CLI::Range(0.1, 3600.0));
  if (const auto code = shoal::cli::Parse(app, "discovery_probe", argc, argv)) return *code;
  try {
    Probe probe(domain);
    std::fprintf(stderr, "discovery_probe: listening on domain %d\n", domain);
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      probe.Poll();
      if (probe.Seen() >= expect && probe.Alive() == 0) break;
      if (std::chrono::steady_clock::now() > deadline) {
        std::fprintf(stderr,
                     "discovery_probe: timeout: saw %d of %d shoal participants, %d still alive\n",
                     probe.Seen(), expect, probe.Alive());
        probe.Print();
        return 1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    probe.Print();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "discovery_probe: %s\n", e.what());
    return 1;
  }
}
