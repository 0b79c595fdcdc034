// SPDX-License-Identifier: Apache-2.0
// RawTap (dds/raw_tap.hpp) against real Cyclone DDS: every topic as wire CDR
// with its head, typed samples where decoded, the notice of a drone whose
// writer is gone, and observers not counted as readers. PeekDroneHead
// (dds/cdr_peek.hpp) on the bytes Cyclone produced and on bad input.
//
// Domain ids (tests/dds owns 150-199): 174 tap, 175 notice.

#include "dds/raw_tap.hpp"

#include <catch2/catch.hpp>
#include <chrono>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "dds/cdr_peek.hpp"
#include "dds/shoal_dds.hpp"

namespace dds = shoal::dds;
using namespace std::chrono_literals;

namespace {

constexpr auto kMatchTimeout = 10s;

/// Takes from the tap until `done` says so or `timeout` passes.
template <typename Done>
bool TakeUntil(dds::RawTap& tap, const dds::RawTap::Visitor& visit, Done done,
               std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    REQUIRE(tap.TakeAll(visit) >= 0);
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

}  // namespace

TEST_CASE("RawTap: wire CDR of every topic, heads read, observers not counted", "[tap]") {
  const dds_domainid_t domain = 174;
  dds::Participant plant(domain, dds::kLoopbackConfig);
  dds::Participant observer(domain, dds::kLoopbackConfig);
  dds::Topic<shoal_Measurement> t_meas(plant);
  dds::Topic<shoal_GroundTruth> t_truth(plant);
  dds::Publisher pub3(plant, {dds::DronePartition(3)});
  dds::Writer<shoal_Measurement> meas(pub3, t_meas);
  dds::Writer<shoal_GroundTruth> truth(plant, t_truth);

  dds::RawTap tap(observer, {}, dds::RawTap::Delivery::kReliable);
  REQUIRE(meas.WaitForReaders(1, kMatchTimeout));
  REQUIRE(truth.WaitForReaders(1, kMatchTimeout));
  // The tap's readers match, but they are observers: the plant's start-up
  // gate does not take them for the drone.
  CHECK(meas.MatchedReaders() == 1);
  CHECK(dds::CountActiveReaders(meas.handle()) == 0);
  CHECK(dds::CountActiveReaders(truth.handle()) == 0);
  dds::Subscriber drone_sub(plant, {dds::DronePartition(3)});
  dds::Reader<shoal_Measurement> drone(drone_sub, t_meas);
  REQUIRE(meas.WaitForReaders(2, kMatchTimeout));
  CHECK(dds::CountActiveReaders(meas.handle()) == 1);

  shoal_Measurement m{};
  m.drone_id = 3;
  m.run_id = 0x1234'5678'9abc'def0ULL;
  m.step = 42;
  m.stamp_ns = 420'000'000;
  m.psi = 0.5;
  REQUIRE(meas.Write(m) == DDS_RETCODE_OK);
  shoal_VehicleTruth v[2]{};
  v[0].id = 3;
  v[0].x = 1.5;
  v[1].id = 4;
  v[1].y = -2.5;
  shoal_GroundTruth g{};
  g.run_id = m.run_id;
  g.step = 42;
  g.stamp_ns = 420'000'000;
  g.vehicles._buffer = v;
  g.vehicles._length = g.vehicles._maximum = 2;
  REQUIRE(truth.Write(g) == DDS_RETCODE_OK);

  std::map<std::string, std::vector<std::byte>> cdr;
  std::map<std::string, dds::TapSample> seen;
  double truth_x = 0, truth_y = 0;
  const auto visit = [&](const dds::TapSample& s) {
    const std::string name(s.topic->info->name);
    cdr[name].assign(s.cdr.begin(), s.cdr.end());
    seen[name] = s;
    if (name == dds::kGroundTruthTopic) {
      const auto& gt = *static_cast<const shoal_GroundTruth*>(s.typed);
      REQUIRE(gt.vehicles._length == 2);
      truth_x = gt.vehicles._buffer[0].x;
      truth_y = gt.vehicles._buffer[1].y;
    }
  };
  REQUIRE(TakeUntil(
      tap, visit, [&] { return seen.size() == 2; }, 5000ms));

  const dds::TapSample& ms = seen.at(std::string(dds::kMeasurementTopic));
  CHECK(ms.valid);
  CHECK(ms.drone_id == 3);
  CHECK(ms.run_id == m.run_id);
  CHECK(ms.stamp_ns == m.stamp_ns);
  CHECK(ms.typed == nullptr);  // recorded, not decoded
  const auto& bytes = cdr.at(std::string(dds::kMeasurementTopic));
  REQUIRE(bytes.size() > 4 + 32);
  CHECK(bytes[0] == std::byte{0});
  const auto head = dds::PeekDroneHead(bytes);
  REQUIRE(head);
  CHECK(head->step == 42);

  const dds::TapSample& gs = seen.at(std::string(dds::kGroundTruthTopic));
  CHECK(gs.drone_id == -1);
  CHECK(gs.run_id == m.run_id);
  CHECK(gs.stamp_ns == g.stamp_ns);
  CHECK(truth_x == 1.5);
  CHECK(truth_y == -2.5);
  CHECK(tap.undecodable() == 0);
}

TEST_CASE("RawTap: a drone whose status writer is gone gives a notice with its id", "[tap]") {
  const dds_domainid_t domain = 175;
  dds::Participant observer(domain, dds::kLoopbackConfig);
  dds::RawTap tap(observer, {}, dds::RawTap::Delivery::kBestEffort);
  std::vector<dds::TapSample> got;
  const auto visit = [&](const dds::TapSample& s) {
    if (s.topic->info->name == dds::kDroneStatusTopic) got.push_back(s);
  };
  {
    dds::Participant drone(domain, dds::kLoopbackConfig);
    dds::Topic<shoal_DroneStatus> topic(drone);
    dds::Publisher pub(drone, {dds::DronePartition(7)});
    dds::Writer<shoal_DroneStatus> writer(pub, topic);
    REQUIRE(writer.WaitForReaders(1, kMatchTimeout));
    shoal_DroneStatus st{};
    st.drone_id = 7;
    st.state = shoal_DRONE_RUNNING;
    st.incarnation = 9;
    REQUIRE(writer.Write(st) == DDS_RETCODE_OK);
    REQUIRE(TakeUntil(
        tap, visit, [&] { return !got.empty(); }, 5000ms));
    CHECK(got[0].valid);
    CHECK(got[0].drone_id == 7);
    CHECK(static_cast<const shoal_DroneStatus*>(got[0].typed)->state == shoal_DRONE_RUNNING);
  }  // the drone's participant is gone: its writer with it
  REQUIRE(TakeUntil(
      tap, visit, [&] { return got.size() >= 2; }, 5000ms));
  CHECK_FALSE(got[1].valid);
  CHECK(got[1].drone_id == 7);
  CHECK(got[1].instance_state != DDS_IST_ALIVE);
  CHECK(got[1].cdr.empty());
}

TEST_CASE("PeekDroneHead: both encodings, both byte orders, bad input refused", "[tap]") {
  // XCDR1 little endian: int32 at 0, the u64s aligned to 8 from the payload.
  std::vector<std::byte> x1(4 + 32, std::byte{0});
  x1[1] = std::byte{0x01};
  x1[4] = std::byte{5};              // drone 5
  x1[4 + 8] = std::byte{9};          // run 9
  x1[4 + 16] = std::byte{3};         // step 3
  x1[4 + 24 + 1] = std::byte{0x01};  // stamp 256
  auto h = dds::PeekDroneHead(x1);
  REQUIRE(h);
  CHECK(h->drone_id == 5);
  CHECK(h->run_id == 9);
  CHECK(h->step == 3);
  CHECK(h->stamp_ns == 256);
  // XCDR2 big endian: the u64s aligned to 4.
  std::vector<std::byte> x2(4 + 28, std::byte{0});
  x2[1] = std::byte{0x06};
  x2[4 + 3] = std::byte{6};          // drone 6
  x2[4 + 4 + 7] = std::byte{10};     // run 10
  x2[4 + 12 + 7] = std::byte{4};     // step 4
  x2[4 + 20 + 6] = std::byte{0x01};  // stamp 256
  h = dds::PeekDroneHead(x2);
  REQUIRE(h);
  CHECK(h->drone_id == 6);
  CHECK(h->run_id == 10);
  CHECK(h->step == 4);
  CHECK(h->stamp_ns == 256);
  // Too short, an unknown or parameter-list encapsulation, empty.
  CHECK_FALSE(dds::PeekDroneHead(std::span(x1).first(20)));
  auto pl = x1;
  pl[1] = std::byte{0x03};  // PL_CDR
  CHECK_FALSE(dds::PeekDroneHead(pl));
  CHECK_FALSE(dds::PeekDroneHead({}));
}
