// SPDX-License-Identifier: Apache-2.0
// Tests of the shoal IDL types and the DDS wrappers against real Cyclone DDS,
// in-process, traffic kept on loopback (kLoopbackConfig).
//
// tests/dds owns DDS domain ids 150-199. One id per test case, so that ctest
// (one process per case) can run them concurrently:
//   150-157 round trip of each topic type     160 partitions
//   161 transient-local late joiner            162 waitset wake
//   163 bad configuration                      164 configuration sharing
//   165 implicit domain                        166 topic/descriptor mismatch
//   167 signal watcher                         168 status liveliness
//   169 adapters through DDS                   170 leak loop (199 under valgrind,
//   171 reliability matching                       via SHOAL_DDS_LEAK_DOMAIN)
//   172 sender partitions                      173 RecorderStatus round trip
//   174-175 RawTap (raw_tap_test.cpp)
// Domain 300 is used as an invalid id (Cyclone accepts 0..232).

#include <signal.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <bit>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <thread>

#include "dds/adapters.hpp"
#include "dds/shoal_dds.hpp"

namespace dds = shoal::dds;
using namespace std::chrono_literals;

namespace {

// Any domain created implicitly (no config) stays on loopback too.
const bool kUriSet = [] {
  setenv("CYCLONEDDS_URI", dds::kLoopbackConfig, 0);
  return true;
}();

constexpr auto kMatchTimeout = 10s;

// ---------------------------------------------------------------------------
// Bit-exact comparisons.

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
#define CHECK_SAME(a, b)                           \
  do {                                             \
    INFO(#a " = " << (a) << ", " #b " = " << (b)); \
    CHECK(SameBits((a), (b)));                     \
  } while (0)

/// Awkward values: NaN with payload, signed zero, infinities, subnormal,
/// extremes, and plain numbers that are not exact in decimal.
class Gen {
 public:
  double D() {
    static constexpr std::array<std::uint64_t, 8> kSpecial{
        0x7ff80000000abcdeULL,  // quiet NaN with payload
        0x8000000000000000ULL,  // -0.0
        0x7ff0000000000000ULL,  // +inf
        0xfff0000000000000ULL,  // -inf
        0x0000000000000001ULL,  // smallest subnormal
        0x7fefffffffffffffULL,  // DBL_MAX
        0x3fb999999999999aULL,  // 0.1
        0xbfd5555555555555ULL,  // -1/3
    };
    const std::uint64_t k = n_++;
    if (k % 3 == 0) return std::bit_cast<double>(kSpecial[(k / 3) % kSpecial.size()]);
    return (k % 2 ? -1.0 : 1.0) * (static_cast<double>(k) + 1.0) / 7.0 *
           std::pow(10.0, static_cast<double>(k % 9) - 4.0);
  }
  std::int32_t I() {
    const std::uint64_t k = n_++;
    const auto magnitude = static_cast<std::int32_t>(0x7fff0000u + (k & 0xffffu));
    return k % 2 ? -magnitude : magnitude;
  }
  std::int64_t L() {
    return std::numeric_limits<std::int64_t>::min() + 12345 + static_cast<std::int64_t>(n_++);
  }
  std::uint64_t U() { return std::numeric_limits<std::uint64_t>::max() - n_++; }
  bool B() { return (n_++ % 2) == 0; }

 private:
  std::uint64_t n_ = 0;
};

void FillString(char* dst, std::size_t capacity_with_nul, std::string_view text) {
  std::memset(dst, 0, capacity_with_nul);
  std::memcpy(dst, text.data(), std::min(text.size(), capacity_with_nul - 1));
}

// ---------------------------------------------------------------------------
// A writer and a reader of T in two participants of one domain.

template <typename T>
struct Loop {
  explicit Loop(dds_domainid_t domain)
      : pub_participant(domain, dds::kLoopbackConfig),
        sub_participant(domain, dds::kLoopbackConfig),
        pub_topic(pub_participant),
        sub_topic(sub_participant),
        writer(pub_participant, pub_topic),
        reader(sub_participant, sub_topic),
        waitset(sub_participant),
        data(reader) {
    waitset.Attach(data, 1);
    REQUIRE(writer.WaitForReaders(1, kMatchTimeout));
    REQUIRE(reader.WaitForWriters(1, kMatchTimeout));
  }

  /// Waits up to `timeout` for a valid sample.
  std::int32_t TakeWithin(dds::Sample<T>& out, std::chrono::nanoseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const std::int32_t n = reader.TakeOne(out);
      if (n != 0) return n;
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= 0ns) return 0;
      (void)waitset.Wait(std::chrono::duration_cast<std::chrono::nanoseconds>(left));
    }
  }

  dds::Participant pub_participant;
  dds::Participant sub_participant;
  dds::Topic<T> pub_topic;
  dds::Topic<T> sub_topic;
  dds::Writer<T> writer;
  dds::Reader<T> reader;
  dds::WaitSet waitset;
  dds::ReadCondition data;
};

template <typename T>
void RoundTrip(dds_domainid_t domain, const T& in, dds::Sample<T>& out) {
  Loop<T> loop(domain);
  REQUIRE(loop.writer.Write(in) == DDS_RETCODE_OK);
  REQUIRE(loop.TakeWithin(out, 5s) == 1);
  CHECK(out.info().valid_data);
  CHECK(loop.reader.TakeOne(out) == 0);  // exactly one sample
}

// ---------------------------------------------------------------------------
// Measurement sample with full sequences; storage owned by a Sample<>.

void FillMeasurement(Gen& g, shoal_Measurement& m) {
  m.drone_id = g.I();
  m.run_id = g.U();
  m.step = g.U();
  m.stamp_ns = g.L();
  m.psi = g.D();
  m.u = g.D();
  m.v = g.D();
  m.r = g.D();
  m.depth = g.D();
  m.depth_rate = g.D();
  shoal_Neighbour* nb = dds::ReserveSequence(m.neighbours, shoal_MAX_NEIGHBOURS);
  REQUIRE(nb != nullptr);
  m.neighbours._length = shoal_MAX_NEIGHBOURS;
  for (int k = 0; k < shoal_MAX_NEIGHBOURS; ++k) {
    nb[k] = {g.I(), g.D(), g.D(), g.D(), g.D(), g.D(), g.D(), g.L(), g.D(), g.D()};
  }
  shoal_Obstacle* ob = dds::ReserveSequence(m.obstacles, shoal_MAX_OBSTACLES);
  REQUIRE(ob != nullptr);
  m.obstacles._length = shoal_MAX_OBSTACLES;
  for (int k = 0; k < shoal_MAX_OBSTACLES; ++k)
    ob[k] = {g.D(), g.D(), g.D(), g.D(), g.D(), k % 2 == 0};
  m.passage = {true, g.D(), g.D(), g.D(), g.D(), g.D()};
  m.has_fix = true;
  m.fix = {g.D(), g.D(), g.D()};
  m.has_reference = true;
  m.reference = {g.D(), g.D(), g.D(), g.D(), g.D(), g.D(), g.D(), g.D(), g.D()};
  shoal_Acoustic* ac = dds::ReserveSequence(m.acoustic, shoal_MAX_ACOUSTIC);
  REQUIRE(ac != nullptr);
  m.acoustic._length = shoal_MAX_ACOUSTIC;
  for (int k = 0; k < shoal_MAX_ACOUSTIC; ++k) ac[k] = {g.I(), g.L(), g.D()};
}

void CheckMeasurement(const shoal_Measurement& a, const shoal_Measurement& b) {
  CHECK(a.drone_id == b.drone_id);
  CHECK(a.run_id == b.run_id);
  CHECK(a.step == b.step);
  CHECK(a.stamp_ns == b.stamp_ns);
  CHECK_SAME(a.psi, b.psi);
  CHECK_SAME(a.u, b.u);
  CHECK_SAME(a.v, b.v);
  CHECK_SAME(a.r, b.r);
  CHECK_SAME(a.depth, b.depth);
  CHECK_SAME(a.depth_rate, b.depth_rate);
  REQUIRE(a.neighbours._length == b.neighbours._length);
  for (std::uint32_t k = 0; k < a.neighbours._length; ++k) {
    const shoal_Neighbour& x = a.neighbours._buffer[k];
    const shoal_Neighbour& y = b.neighbours._buffer[k];
    CHECK(x.id == y.id);
    CHECK_SAME(x.px, y.px);
    CHECK_SAME(x.py, y.py);
    CHECK_SAME(x.psi, y.psi);
    CHECK_SAME(x.vx, y.vx);
    CHECK_SAME(x.vy, y.vy);
    CHECK_SAME(x.r, y.r);
    CHECK(x.stamp_ns == y.stamp_ns);
    CHECK_SAME(x.dz, y.dz);
    CHECK_SAME(x.dz_rate, y.dz_rate);
  }
  REQUIRE(a.obstacles._length == b.obstacles._length);
  for (std::uint32_t k = 0; k < a.obstacles._length; ++k) {
    CHECK_SAME(a.obstacles._buffer[k].px, b.obstacles._buffer[k].px);
    CHECK_SAME(a.obstacles._buffer[k].py, b.obstacles._buffer[k].py);
    CHECK_SAME(a.obstacles._buffer[k].radius, b.obstacles._buffer[k].radius);
    CHECK_SAME(a.obstacles._buffer[k].vx, b.obstacles._buffer[k].vx);
    CHECK_SAME(a.obstacles._buffer[k].vy, b.obstacles._buffer[k].vy);
    CHECK(a.obstacles._buffer[k].hull == b.obstacles._buffer[k].hull);
  }
  CHECK(a.passage.valid == b.passage.valid);
  CHECK_SAME(a.passage.width, b.passage.width);
  CHECK_SAME(a.passage.delta, b.passage.delta);
  CHECK_SAME(a.passage.to_entrance, b.passage.to_entrance);
  CHECK_SAME(a.passage.length, b.passage.length);
  CHECK_SAME(a.passage.axis_psi, b.passage.axis_psi);
  CHECK(a.has_fix == b.has_fix);
  CHECK_SAME(a.fix.x, b.fix.x);
  CHECK_SAME(a.fix.y, b.fix.y);
  CHECK_SAME(a.fix.psi, b.fix.psi);
  CHECK(a.has_reference == b.has_reference);
  CHECK_SAME(a.reference.x, b.reference.x);
  CHECK_SAME(a.reference.y, b.reference.y);
  CHECK_SAME(a.reference.psi, b.reference.psi);
  CHECK_SAME(a.reference.vx, b.reference.vx);
  CHECK_SAME(a.reference.vy, b.reference.vy);
  CHECK_SAME(a.reference.r, b.reference.r);
  CHECK_SAME(a.reference.s, b.reference.s);
  CHECK_SAME(a.reference.z, b.reference.z);
  CHECK_SAME(a.reference.z_rate, b.reference.z_rate);
  REQUIRE(a.acoustic._length == b.acoustic._length);
  for (std::uint32_t k = 0; k < a.acoustic._length; ++k) {
    CHECK(a.acoustic._buffer[k].from == b.acoustic._buffer[k].from);
    CHECK(a.acoustic._buffer[k].sent_ns == b.acoustic._buffer[k].sent_ns);
    CHECK_SAME(a.acoustic._buffer[k].formation_scale, b.acoustic._buffer[k].formation_scale);
  }
}

/// A domain measurement with every capacity used.
shoal::Measurement FullDomainMeasurement(std::uint64_t step, double period_s) {
  shoal::Measurement m;
  m.step = step;
  m.t_s = static_cast<double>(step) * period_s;
  m.psi = -0.7853981633974483;
  m.nu = shoal::Vector3d(0.31, -0.02, 1.0 / 3.0);
  m.depth = 4.25;
  m.depth_rate = -0.125;
  m.n_neighbours = shoal::kMaxNeighbours;
  for (int k = 0; k < m.n_neighbours; ++k) {
    auto& o = m.neighbours[static_cast<std::size_t>(k)];
    o.id = k + 2;
    o.p_ij_b = shoal::Vector2d(k * 0.1, -k / 3.0);
    o.psi_ij = std::remainder(k * 0.7, 2 * M_PI);
    o.v_ij_b = shoal::Vector2d(1e-9 * k, -0.0);
    o.r_ij = k * 1e-3;
    o.dz = -0.5 + 0.1 * k;
    o.dz_rate = 0.01 * k;
    const std::uint64_t image_step = step - step % 5;  // 20 Hz camera, held
    o.stamp_s = static_cast<double>(image_step) * period_s;
  }
  m.n_obstacles = shoal::kMaxObstacles;
  for (int k = 0; k < m.n_obstacles; ++k) {
    m.obstacles[static_cast<std::size_t>(k)].p_io_b = shoal::Vector2d(15.0 - k, 9.0 + k);
    m.obstacles[static_cast<std::size_t>(k)].radius = 0.25;
    m.obstacles[static_cast<std::size_t>(k)].v_io_b = shoal::Vector2d(-0.2 + 0.01 * k, 0.05);
    m.obstacles[static_cast<std::size_t>(k)].hull = k % 3 == 1;
  }
  m.passage = {true, 8.0, 2.0, -1.5, 20.0, -0.25};
  m.has_fix = true;
  m.eta = shoal::Vector3d(6.0, 0.1, 1.5708);
  m.has_reference = true;
  m.reference.p_n = shoal::Vector2d(0.0, 6.0 + m.t_s * 0.2);
  m.reference.psi = M_PI / 2;
  m.reference.v_n = shoal::Vector2d(0.0, 0.2);
  m.reference.r = 0.0;
  m.reference.s = m.t_s * 0.2;
  m.reference.z = 6.0;
  m.reference.z_rate = 0.05;
  m.n_acoustic = shoal::kMaxAcoustic;
  for (int k = 0; k < m.n_acoustic; ++k) {
    m.acoustic[static_cast<std::size_t>(k)] = {1, m.t_s - 0.5 - k * 0.01, 0.6 + 0.05 * k};
  }
  m.own_stamp_s = m.t_s;
  m.n_lost = shoal::kMaxLost;
  for (int k = 0; k < m.n_lost; ++k) m.lost[static_cast<std::size_t>(k)] = 100 + k;
  return m;
}

void CheckDomainMeasurement(const shoal::Measurement& a, const shoal::Measurement& b) {
  CHECK(a.step == b.step);
  CHECK_SAME(a.t_s, b.t_s);
  CHECK_SAME(a.own_stamp_s, b.own_stamp_s);
  CHECK_SAME(a.psi, b.psi);
  for (int i = 0; i < 3; ++i) CHECK_SAME(a.nu[i], b.nu[i]);
  CHECK_SAME(a.depth, b.depth);
  CHECK_SAME(a.depth_rate, b.depth_rate);
  REQUIRE(a.n_lost == b.n_lost);
  for (std::size_t k = 0; k < static_cast<std::size_t>(a.n_lost); ++k)
    CHECK(a.lost[k] == b.lost[k]);
  REQUIRE(a.n_neighbours == b.n_neighbours);
  for (std::size_t k = 0; k < static_cast<std::size_t>(a.n_neighbours); ++k) {
    const auto& x = a.neighbours[k];
    const auto& y = b.neighbours[k];
    CHECK(x.id == y.id);
    CHECK_SAME(x.p_ij_b.x(), y.p_ij_b.x());
    CHECK_SAME(x.p_ij_b.y(), y.p_ij_b.y());
    CHECK_SAME(x.psi_ij, y.psi_ij);
    CHECK_SAME(x.v_ij_b.x(), y.v_ij_b.x());
    CHECK_SAME(x.v_ij_b.y(), y.v_ij_b.y());
    CHECK_SAME(x.r_ij, y.r_ij);
    CHECK_SAME(x.dz, y.dz);
    CHECK_SAME(x.dz_rate, y.dz_rate);
    CHECK(std::fabs(x.stamp_s - y.stamp_s) <= 0.5e-9);  // nanosecond resolution on the wire
  }
  REQUIRE(a.n_obstacles == b.n_obstacles);
  for (std::size_t k = 0; k < static_cast<std::size_t>(a.n_obstacles); ++k) {
    CHECK_SAME(a.obstacles[k].p_io_b.x(), b.obstacles[k].p_io_b.x());
    CHECK_SAME(a.obstacles[k].p_io_b.y(), b.obstacles[k].p_io_b.y());
    CHECK_SAME(a.obstacles[k].radius, b.obstacles[k].radius);
    CHECK_SAME(a.obstacles[k].v_io_b.x(), b.obstacles[k].v_io_b.x());
    CHECK_SAME(a.obstacles[k].v_io_b.y(), b.obstacles[k].v_io_b.y());
    CHECK(a.obstacles[k].hull == b.obstacles[k].hull);
  }
  CHECK(a.passage.valid == b.passage.valid);
  CHECK_SAME(a.passage.width, b.passage.width);
  CHECK_SAME(a.passage.delta, b.passage.delta);
  CHECK_SAME(a.passage.to_entrance, b.passage.to_entrance);
  CHECK_SAME(a.passage.length, b.passage.length);
  CHECK_SAME(a.passage.axis_psi, b.passage.axis_psi);
  CHECK(a.has_fix == b.has_fix);
  for (int i = 0; i < 3; ++i) CHECK_SAME(a.eta[i], b.eta[i]);
  CHECK(a.has_reference == b.has_reference);
  CHECK_SAME(a.reference.p_n.x(), b.reference.p_n.x());
  CHECK_SAME(a.reference.p_n.y(), b.reference.p_n.y());
  CHECK_SAME(a.reference.psi, b.reference.psi);
  CHECK_SAME(a.reference.v_n.x(), b.reference.v_n.x());
  CHECK_SAME(a.reference.v_n.y(), b.reference.v_n.y());
  CHECK_SAME(a.reference.r, b.reference.r);
  CHECK_SAME(a.reference.s, b.reference.s);
  CHECK_SAME(a.reference.z, b.reference.z);
  CHECK_SAME(a.reference.z_rate, b.reference.z_rate);
  REQUIRE(a.n_acoustic == b.n_acoustic);
  for (std::size_t k = 0; k < static_cast<std::size_t>(a.n_acoustic); ++k) {
    CHECK(a.acoustic[k].from == b.acoustic[k].from);
    CHECK(std::fabs(a.acoustic[k].sent_s - b.acoustic[k].sent_s) <= 0.5e-9);
    CHECK_SAME(a.acoustic[k].formation_scale, b.acoustic[k].formation_scale);
  }
}

}  // namespace

// ===========================================================================
// Round trip of every topic type, every field bit-exact.

TEST_CASE("Measurement round trip preserves every field", "[roundtrip]") {
  Gen g;
  dds::Sample<shoal_Measurement> in;
  FillMeasurement(g, *in);
  dds::Sample<shoal_Measurement> out;
  RoundTrip<shoal_Measurement>(150, *in, out);
  CheckMeasurement(*in, *out);
}

TEST_CASE("ThrustCommand round trip preserves every field", "[roundtrip]") {
  Gen g;
  shoal_ThrustCommand in{g.I(), g.U(), g.U(), g.L(), g.D(), g.D(), g.D(), g.D(), true, g.L(), 7u};
  dds::Sample<shoal_ThrustCommand> out;
  RoundTrip<shoal_ThrustCommand>(151, in, out);
  CHECK(out->drone_id == in.drone_id);
  CHECK(out->run_id == in.run_id);
  CHECK(out->step == in.step);
  CHECK(out->stamp_ns == in.stamp_ns);
  CHECK_SAME(out->tau_x, in.tau_x);
  CHECK_SAME(out->tau_y, in.tau_y);
  CHECK_SAME(out->tau_n, in.tau_n);
  CHECK_SAME(out->tau_z, in.tau_z);
  CHECK(out->valid == in.valid);
  CHECK(out->measurement_stamp_ns == in.measurement_stamp_ns);
  CHECK(out->acoustic_sent == in.acoustic_sent);
}

TEST_CASE("AcousticOut round trip preserves every field", "[roundtrip]") {
  Gen g;
  shoal_AcousticOut in{g.I(), g.U(), g.U(), g.L(), g.D(), g.L()};
  dds::Sample<shoal_AcousticOut> out;
  RoundTrip<shoal_AcousticOut>(152, in, out);
  CHECK(out->drone_id == in.drone_id);
  CHECK(out->run_id == in.run_id);
  CHECK(out->step == in.step);
  CHECK(out->stamp_ns == in.stamp_ns);
  CHECK_SAME(out->formation_scale, in.formation_scale);
  CHECK(out->sent_ns == in.sent_ns);
}

TEST_CASE("GroundTruth round trip preserves every field", "[roundtrip]") {
  Gen g;
  dds::Sample<shoal_GroundTruth> in;
  in->run_id = g.U();
  in->step = g.U();
  in->stamp_ns = g.L();
  shoal_VehicleTruth* v = dds::ReserveSequence(in->vehicles, shoal_MAX_VEHICLES);
  REQUIRE(v != nullptr);
  in->vehicles._length = shoal_MAX_VEHICLES;
  for (int k = 0; k < shoal_MAX_VEHICLES; ++k) {
    v[k] = {g.I(), g.D(), g.D(), g.D(), g.D(), g.D(), g.D(), g.D(),
            g.D(), g.D(), g.D(), g.D(), g.D(), g.D(), g.D()};
  }
  dds::Sample<shoal_GroundTruth> out;
  RoundTrip<shoal_GroundTruth>(153, *in, out);
  CHECK(out->run_id == in->run_id);
  CHECK(out->step == in->step);
  CHECK(out->stamp_ns == in->stamp_ns);
  REQUIRE(out->vehicles._length == shoal_MAX_VEHICLES);
  for (int k = 0; k < shoal_MAX_VEHICLES; ++k) {
    const shoal_VehicleTruth& a = in->vehicles._buffer[k];
    const shoal_VehicleTruth& b = out->vehicles._buffer[k];
    CHECK(a.id == b.id);
    CHECK_SAME(a.x, b.x);
    CHECK_SAME(a.y, b.y);
    CHECK_SAME(a.psi, b.psi);
    CHECK_SAME(a.u, b.u);
    CHECK_SAME(a.v, b.v);
    CHECK_SAME(a.r, b.r);
    CHECK_SAME(a.tau_x, b.tau_x);
    CHECK_SAME(a.tau_y, b.tau_y);
    CHECK_SAME(a.tau_n, b.tau_n);
    CHECK_SAME(a.z, b.z);
    CHECK_SAME(a.phi, b.phi);
    CHECK_SAME(a.theta, b.theta);
    CHECK_SAME(a.w, b.w);
    CHECK_SAME(a.tau_z, b.tau_z);
  }
}

TEST_CASE("DroneTelemetry round trip preserves every field", "[roundtrip]") {
  Gen g;
  shoal_DroneTelemetry in{};
  in.drone_id = g.I();
  in.run_id = g.U();
  in.step = g.U();
  in.stamp_ns = g.L();
  for (auto* arr : {in.tau, in.u_c, in.u_nn, in.u_r, in.u_ca, in.u_oa}) {
    for (int i = 0; i < 3; ++i) arr[i] = g.D();
  }
  for (double& e : in.e) e = g.D();
  in.c = g.D();
  in.w_norm = g.D();
  in.s_robust = g.D();
  in.formation_scale = g.D();
  in.detour_active = true;
  in.mode = g.I();
  in.oldest_observation_age_s = g.D();
  in.tau_z = g.D();
  in.e_z = g.D();
  in.delta[0] = g.D();
  in.delta[1] = g.D();
  in.delta_z = g.D();
  dds::Sample<shoal_DroneTelemetry> out;
  RoundTrip<shoal_DroneTelemetry>(154, in, out);
  CHECK(out->drone_id == in.drone_id);
  CHECK(out->run_id == in.run_id);
  CHECK(out->step == in.step);
  CHECK(out->stamp_ns == in.stamp_ns);
  for (int i = 0; i < 3; ++i) {
    CHECK_SAME(out->tau[i], in.tau[i]);
    CHECK_SAME(out->u_c[i], in.u_c[i]);
    CHECK_SAME(out->u_nn[i], in.u_nn[i]);
    CHECK_SAME(out->u_r[i], in.u_r[i]);
    CHECK_SAME(out->u_ca[i], in.u_ca[i]);
    CHECK_SAME(out->u_oa[i], in.u_oa[i]);
  }
  for (int i = 0; i < 6; ++i) CHECK_SAME(out->e[i], in.e[i]);
  CHECK_SAME(out->c, in.c);
  CHECK_SAME(out->w_norm, in.w_norm);
  CHECK_SAME(out->s_robust, in.s_robust);
  CHECK_SAME(out->formation_scale, in.formation_scale);
  CHECK(out->detour_active == in.detour_active);
  CHECK(out->mode == in.mode);
  CHECK_SAME(out->oldest_observation_age_s, in.oldest_observation_age_s);
  CHECK_SAME(out->tau_z, in.tau_z);
  CHECK_SAME(out->e_z, in.e_z);
  CHECK_SAME(out->delta[0], in.delta[0]);
  CHECK_SAME(out->delta[1], in.delta[1]);
  CHECK_SAME(out->delta_z, in.delta_z);
}

TEST_CASE("DroneStatus round trip preserves every field", "[roundtrip]") {
  Gen g;
  shoal_DroneStatus in{};
  in.drone_id = g.I();
  in.run_id = g.U();
  in.step = g.U();
  in.stamp_ns = g.L();
  in.state = shoal_DRONE_FAILSAFE;
  const std::string detail(64, 'x');  // the full bound of string<64>
  FillString(in.detail, sizeof in.detail, detail);
  dds::Sample<shoal_DroneStatus> out;
  RoundTrip<shoal_DroneStatus>(155, in, out);
  CHECK(out->drone_id == in.drone_id);
  CHECK(out->run_id == in.run_id);
  CHECK(out->step == in.step);
  CHECK(out->stamp_ns == in.stamp_ns);
  CHECK(out->state == shoal_DRONE_FAILSAFE);
  CHECK(static_cast<int>(out->state) == 4);
  CHECK(std::string(out->detail) == detail);
}

TEST_CASE("PlantStatus round trip preserves every field", "[roundtrip]") {
  Gen g;
  shoal_PlantStatus in{};
  in.run_id = g.U();
  in.step = g.U();
  in.stamp_ns = g.L();
  in.state = shoal_PLANT_ERROR;
  in.misses = g.I();
  FillString(in.detail, sizeof in.detail,
             "integration diverged at step 1234: |nu| = inf (UTF-8: ψ ν τ)");
  in.lost_drones = g.I();
  in.latency_samples = g.L();
  in.latency_p50_us = g.D();
  in.latency_p99_us = g.D();
  in.latency_max_us = g.D();
  in.late_commands = g.I();
  in.start_lateness_p99_us = g.D();
  in.start_lateness_max_us = g.D();
  in.rejected_samples = g.I();
  dds::Sample<shoal_PlantStatus> out;
  RoundTrip<shoal_PlantStatus>(156, in, out);
  CHECK(out->run_id == in.run_id);
  CHECK(out->step == in.step);
  CHECK(out->stamp_ns == in.stamp_ns);
  CHECK(out->state == shoal_PLANT_ERROR);
  CHECK(out->misses == in.misses);
  CHECK(out->lost_drones == in.lost_drones);
  CHECK(out->latency_samples == in.latency_samples);
  CHECK_SAME(out->latency_p50_us, in.latency_p50_us);
  CHECK_SAME(out->latency_p99_us, in.latency_p99_us);
  CHECK_SAME(out->latency_max_us, in.latency_max_us);
  CHECK(out->late_commands == in.late_commands);
  CHECK_SAME(out->start_lateness_p99_us, in.start_lateness_p99_us);
  CHECK_SAME(out->start_lateness_max_us, in.start_lateness_max_us);
  CHECK(out->rejected_samples == in.rejected_samples);
  CHECK(std::string(out->detail) == std::string(in.detail));
}

TEST_CASE("RunControl round trip preserves every field", "[roundtrip]") {
  Gen g;
  shoal_RunControl in{};
  in.run_id = g.U();
  in.step = g.U();
  in.stamp_ns = g.L();
  in.command = shoal_RUN_STOP;
  FillString(in.scenario_path, sizeof in.scenario_path, std::string(256, 'p'));
  in.clock = shoal_CLOCK_REALTIME;
  in.rate_factor = g.D();
  dds::Sample<shoal_RunControl> out;
  RoundTrip<shoal_RunControl>(157, in, out);
  CHECK(out->run_id == in.run_id);
  CHECK(out->step == in.step);
  CHECK(out->stamp_ns == in.stamp_ns);
  CHECK(out->command == shoal_RUN_STOP);
  CHECK(std::string(out->scenario_path) == std::string(256, 'p'));
  CHECK(out->clock == shoal_CLOCK_REALTIME);
  CHECK_SAME(out->rate_factor, in.rate_factor);
}

TEST_CASE("RecorderStatus round trip preserves every field", "[roundtrip]") {
  Gen g;
  shoal_RecorderStatus in{};
  in.run_id = g.U();
  in.recorded_steps = g.U();
  dds::Sample<shoal_RecorderStatus> out;
  RoundTrip<shoal_RecorderStatus>(173, in, out);
  CHECK(out->run_id == in.run_id);
  CHECK(out->recorded_steps == in.recorded_steps);
}

// ===========================================================================

TEST_CASE("Partitions isolate drones: drone/2 receives nothing written in drone/3", "[partition]") {
  const dds_domainid_t domain = 160;
  dds::Participant plant(domain, dds::kLoopbackConfig);
  dds::Participant drones(domain, dds::kLoopbackConfig);
  dds::Topic<shoal_Measurement> plant_topic(plant);
  dds::Topic<shoal_Measurement> drone_topic(drones);

  dds::Publisher pub3(plant, {dds::DronePartition(3)});
  dds::Writer<shoal_Measurement> writer3(pub3, plant_topic);

  dds::Subscriber sub2(drones, {dds::DronePartition(2)});
  dds::Subscriber sub3(drones, {dds::DronePartition(3)});
  dds::Subscriber sub_all(drones, {dds::kAllDronesPartition});
  dds::Reader<shoal_Measurement> reader2(sub2, drone_topic);
  dds::Reader<shoal_Measurement> reader3(sub3, drone_topic);
  dds::Reader<shoal_Measurement> reader_all(sub_all, drone_topic);

  CHECK(dds::DronePartition(3) == "drone/3");
  REQUIRE(writer3.WaitForReaders(2, kMatchTimeout));  // reader3 and the wildcard reader
  REQUIRE(reader3.WaitForWriters(1, kMatchTimeout));
  REQUIRE(reader_all.WaitForWriters(1, kMatchTimeout));

  constexpr int kSamples = 5;
  for (int k = 0; k < kSamples; ++k) {
    shoal_Measurement m{};
    m.drone_id = 3;
    m.step = static_cast<std::uint64_t>(k);
    REQUIRE(writer3.Write(m) == DDS_RETCODE_OK);
  }

  auto count_within = [](dds::Reader<shoal_Measurement>& r, int want, std::chrono::milliseconds t) {
    dds::SampleBuffer<shoal_Measurement, 8> buf;
    int got = 0;
    const auto deadline = std::chrono::steady_clock::now() + t;
    while (std::chrono::steady_clock::now() < deadline && got < want) {
      const std::int32_t n = r.TakeInto(buf);
      REQUIRE(n >= 0);
      for (std::int32_t i = 0; i < n; ++i) {
        if (buf.info(static_cast<std::size_t>(i)).valid_data) {
          CHECK(buf[static_cast<std::size_t>(i)].drone_id == 3);
          ++got;
        }
      }
      if (n == 0) std::this_thread::sleep_for(5ms);
    }
    return got;
  };
  CHECK(count_within(reader3, kSamples, 5000ms) == kSamples);
  CHECK(count_within(reader_all, kSamples, 5000ms) == kSamples);
  // The other drone: no match, no data (the writers have long delivered above).
  CHECK(reader2.MatchedWriters() == 0);
  CHECK(count_within(reader2, 1, 300ms) == 0);
  CHECK(writer3.MatchedReaders() == 2);
}

TEST_CASE("DroneSenders names the drone partition a sample's writer publishes in", "[partition]") {
  const dds_domainid_t domain = 172;
  dds::Participant drones(domain, dds::kLoopbackConfig);
  dds::Participant plant(domain, dds::kLoopbackConfig);
  dds::Topic<shoal_ThrustCommand> drone_topic(drones);
  dds::Topic<shoal_ThrustCommand> plant_topic(plant);
  dds::Subscriber all(plant, {dds::kAllDronesPartition, ""});
  dds::Reader<shoal_ThrustCommand> reader(all, plant_topic);
  dds::DroneSenders senders(reader.handle());

  dds::Publisher pub2(drones, {dds::DronePartition(2)});
  dds::Publisher pub_default(drones);
  dds::Publisher pub_two(drones, {dds::DronePartition(2), dds::DronePartition(3)});
  dds::Publisher pub_odd(drones, {"drone/2x"});
  dds::Writer<shoal_ThrustCommand> w2(pub2, drone_topic);
  dds::Writer<shoal_ThrustCommand> w_default(pub_default, drone_topic);
  dds::Writer<shoal_ThrustCommand> w_two(pub_two, drone_topic);
  dds::Writer<shoal_ThrustCommand> w_odd(pub_odd, drone_topic);
  REQUIRE(reader.WaitForWriters(4, kMatchTimeout));
  // Each writer claims to be drone 3; only the partition tells the truth.
  std::map<std::int32_t, dds::Writer<shoal_ThrustCommand>*> by_tag{
      {1, &w2}, {2, &w_default}, {3, &w_two}, {4, &w_odd}};
  for (auto& [tag, w] : by_tag) {
    shoal_ThrustCommand c{};
    c.drone_id = 3;
    c.step = static_cast<std::uint64_t>(tag);
    REQUIRE(w->Write(c) == DDS_RETCODE_OK);
  }
  std::map<std::uint64_t, int> sender_of;
  dds::Sample<shoal_ThrustCommand> c;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (sender_of.size() < 4 && std::chrono::steady_clock::now() < deadline) {
    if (reader.TakeOne(c) > 0) {
      sender_of[c->step] = senders.DroneOf(c.info().publication_handle);
    } else {
      std::this_thread::sleep_for(5ms);
    }
  }
  REQUIRE(sender_of.size() == 4);
  CHECK(sender_of[1] == 2);                                     // drone/2
  CHECK(sender_of[2] == dds::DroneSenders::kNoDronePartition);  // the default partition
  CHECK(sender_of[3] == dds::DroneSenders::kNoDronePartition);  // two: no single sender
  CHECK(sender_of[4] == dds::DroneSenders::kNoDronePartition);  // not a drone partition
  // Cached: the same answer for the same writer, and unknown handles are nobody.
  dds_instance_handle_t w2_handle = 0;
  REQUIRE(dds_get_instance_handle(w2.handle(), &w2_handle) == DDS_RETCODE_OK);
  CHECK(senders.DroneOf(w2_handle) == 2);
  CHECK(senders.DroneOf(0) == dds::DroneSenders::kUnknownWriter);
  // Poll learns writers as they match: a writer that leaves after its first
  // sample is taken still has a known sender.
  dds::Publisher pub5(drones, {dds::DronePartition(5)});
  auto w5 = std::make_unique<dds::Writer<shoal_ThrustCommand>>(pub5, drone_topic);
  REQUIRE(reader.WaitForWriters(5, kMatchTimeout));
  senders.Poll();
  dds_instance_handle_t w5_handle = 0;
  REQUIRE(dds_get_instance_handle(w5->handle(), &w5_handle) == DDS_RETCODE_OK);
  w5.reset();
  const auto gone = std::chrono::steady_clock::now() + 5s;
  while (reader.MatchedWriters() > 4 && std::chrono::steady_clock::now() < gone) {
    std::this_thread::sleep_for(5ms);
  }
  REQUIRE(reader.MatchedWriters() == 4);
  CHECK(senders.DroneOf(w5_handle) == 5);
}

TEST_CASE("Transient-local RunControl reaches a late-joining reader", "[durability]") {
  const dds_domainid_t domain = 161;
  dds::Participant supervisor(domain, dds::kLoopbackConfig);
  dds::Topic<shoal_RunControl> topic(supervisor);
  dds::Writer<shoal_RunControl> writer(supervisor, topic);

  shoal_RunControl cmd{};
  cmd.run_id = 42;
  cmd.clock = shoal_CLOCK_LOCKSTEP;
  cmd.rate_factor = 1.0;
  FillString(cmd.scenario_path, sizeof cmd.scenario_path, "/opt/shoal/scenarios/paper.yaml");
  cmd.command = shoal_RUN_CONFIGURE;
  REQUIRE(writer.Write(cmd) == DDS_RETCODE_OK);
  cmd.command = shoal_RUN_START;
  REQUIRE(writer.Write(cmd) == DDS_RETCODE_OK);

  // A process that starts after the commands were written.
  dds::Participant late(domain, dds::kLoopbackConfig);
  dds::Topic<shoal_RunControl> late_topic(late);
  dds::Reader<shoal_RunControl> reader(late, late_topic);
  // A volatile reader of the same topic gets no history: the contrast.
  dds::Reader<shoal_RunControl> volatile_reader(late, late_topic, dds::CommandQos());
  REQUIRE(reader.WaitForWriters(1, kMatchTimeout));
  REQUIRE(volatile_reader.WaitForWriters(1, kMatchTimeout));

  dds::WaitSet ws(late);
  dds::ReadCondition data(reader);
  ws.Attach(data, 7);
  std::array<dds_attach_t, 2> triggered{};
  REQUIRE(ws.Wait(DDS_SECS(5), triggered) == 1);
  CHECK(triggered[0] == 7);

  dds::Sample<shoal_RunControl> got;
  REQUIRE(reader.TakeOne(got) == 1);
  CHECK(got->command == shoal_RUN_START);  // keep-last 1: the current command
  CHECK(got->run_id == 42);
  CHECK(std::string(got->scenario_path) == "/opt/shoal/scenarios/paper.yaml");
  CHECK(reader.TakeOne(got) == 0);
  std::this_thread::sleep_for(100ms);
  CHECK(volatile_reader.TakeOne(got) == 0);
}

TEST_CASE("WaitSet::Wake wakes a waiting thread promptly", "[waitset]") {
  dds::Participant p(162, dds::kLoopbackConfig);
  dds::WaitSet ws(p);

  std::thread waker([&ws] {
    std::this_thread::sleep_for(50ms);
    CHECK(ws.Wake() == DDS_RETCODE_OK);
  });
  std::array<dds_attach_t, 4> triggered{};
  const auto t0 = std::chrono::steady_clock::now();
  const std::int32_t n = ws.Wait(DDS_SECS(10), triggered);
  const auto waited = std::chrono::steady_clock::now() - t0;
  waker.join();
  REQUIRE(n == 1);
  CHECK(triggered[0] == dds::WaitSet::kWakeToken);
  CHECK(waited >= 40ms);
  CHECK(waited < 1s);

  // Sticky until cleared.
  CHECK(ws.WakeRequested());
  const auto t1 = std::chrono::steady_clock::now();
  CHECK(ws.Wait(DDS_SECS(10)) == 1);
  CHECK(std::chrono::steady_clock::now() - t1 < 1s);
  CHECK(ws.ClearWake() == DDS_RETCODE_OK);
  CHECK_FALSE(ws.WakeRequested());
  CHECK(ws.Wait(20ms) == 0);  // timeout

  // A separate guard condition with its own token; WaitUntil.
  dds::GuardCondition guard(p);
  ws.Attach(guard, 99);
  std::thread trigger([&guard] {
    std::this_thread::sleep_for(20ms);
    CHECK(guard.Trigger() == DDS_RETCODE_OK);
  });
  const std::int32_t m = ws.WaitUntil(dds_time() + DDS_SECS(10), triggered);
  trigger.join();
  REQUIRE(m == 1);
  CHECK(triggered[0] == 99);
  CHECK(guard.TakeTriggered());
  CHECK_FALSE(guard.Triggered());
  ws.Detach(guard);
}

TEST_CASE("SignalWatcher turns a signal into a waitset wake-up", "[waitset][signal]") {
  // Any thread that did not block the signal (none should exist) runs this
  // no-op instead of dying, and the test then fails on the timeout.
  struct sigaction noop {};
  noop.sa_handler = [](int) {};
  sigemptyset(&noop.sa_mask);
  struct sigaction old {};
  REQUIRE(sigaction(SIGUSR2, &noop, &old) == 0);
  {
    std::atomic<dds::WaitSet*> target{nullptr};
    dds::SignalWatcher watcher(
        [&target](int) {
          if (dds::WaitSet* ws = target.load()) (void)ws->Wake();
        },
        {SIGUSR2});
    dds::Participant p(167, dds::kLoopbackConfig);  // after the watcher: Cyclone's threads block it
    dds::WaitSet ws(p);
    target = &ws;
    REQUIRE(kill(getpid(), SIGUSR2) == 0);  // process-directed, like Ctrl-C
    std::array<dds_attach_t, 2> triggered{};
    const auto t0 = std::chrono::steady_clock::now();
    REQUIRE(ws.Wait(DDS_SECS(5), triggered) == 1);
    CHECK(triggered[0] == dds::WaitSet::kWakeToken);
    CHECK(std::chrono::steady_clock::now() - t0 < 1s);
    CHECK(watcher.last_signal() == SIGUSR2);
    target = nullptr;
  }
  sigaction(SIGUSR2, &old, nullptr);
}

// ===========================================================================
// Errors.

TEST_CASE("An invalid domain id throws dds::Error with Cyclone's text", "[error]") {
  try {
    dds::Participant p(300, nullptr);
    FAIL("no exception");
  } catch (const dds::Error& e) {
    CHECK(e.code() < 0);
    CHECK(e.call() == "dds_create_participant(domain 300)");
    const std::string what = e.what();
    CHECK_THAT(what, Catch::Contains(std::string(dds_strretcode(-e.code()))));
    CHECK_THAT(what, Catch::Contains("dds_create_participant(domain 300) failed"));
  }
  try {
    dds::Participant p(300, dds::kLoopbackConfig);
    FAIL("no exception");
  } catch (const dds::Error& e) {
    CHECK(e.call() == "dds_create_domain(domain 300)");
    CHECK_THAT(std::string(e.what()), Catch::Contains(std::string(dds_strretcode(-e.code()))));
  }
}

TEST_CASE("A bad configuration throws dds::Error with Cyclone's text", "[error]") {
  for (const char* config :
       {"<CycloneDDS><Domain><Bogus/></Domain></CycloneDDS>", "<CycloneDDS",
        "<CycloneDDS><Domain><General><Interfaces><NetworkInterface "
        "address=\"203.0.113.7\"/></Interfaces></General></Domain></CycloneDDS>"}) {
    INFO(config);
    try {
      dds::Participant p(163, config);
      FAIL("no exception");
    } catch (const dds::Error& e) {
      CHECK(e.code() < 0);
      CHECK(e.call() == "dds_create_domain(domain 163)");
      CHECK_THAT(std::string(e.what()), Catch::Contains(std::string(dds_strretcode(-e.code()))));
    }
  }
}

TEST_CASE("Check throws with the call and Cyclone's text, passes handles through", "[error]") {
  CHECK(dds::Check(5, "dds_something") == 5);
  CHECK(dds::Check(0, "dds_something") == 0);
  try {
    dds::Check(DDS_RETCODE_TIMEOUT, "dds_write(shoal/Measurement)");
    FAIL("no exception");
  } catch (const dds::Error& e) {
    CHECK(e.code() == DDS_RETCODE_TIMEOUT);
    CHECK(std::string(e.what()) == "dds_write(shoal/Measurement) failed: " +
                                       std::string(dds_strretcode(-DDS_RETCODE_TIMEOUT)) + " (rc " +
                                       std::to_string(DDS_RETCODE_TIMEOUT) + ")");
  }
  CHECK(dds::RetcodeText(DDS_RETCODE_BAD_PARAMETER) == dds_strretcode(-DDS_RETCODE_BAD_PARAMETER));
}

TEST_CASE("Participants of one process share a configured domain", "[participant]") {
  const dds_domainid_t domain = 164;
  auto a = std::make_unique<dds::Participant>(domain, dds::kLoopbackConfig);
  dds::Participant same(domain, dds::kLoopbackConfig);  // same config: joins
  dds::Participant joins(domain, nullptr);              // no config: joins
  CHECK(same.domain_id() == domain);
  try {
    dds::Participant other(domain, "<CycloneDDS/>");
    FAIL("no exception");
  } catch (const dds::Error& e) {
    CHECK(e.code() == DDS_RETCODE_PRECONDITION_NOT_MET);
    CHECK_THAT(std::string(e.what()), Catch::Contains("different configuration"));
  }
  // The first owner leaves; the domain lives on for the others.
  a.reset();
  dds::Topic<shoal_DroneStatus> topic(joins);
  dds::Writer<shoal_DroneStatus> w(joins, topic);
  dds::Topic<shoal_DroneStatus> topic2(same);
  dds::Reader<shoal_DroneStatus> r(same, topic2);
  CHECK(w.WaitForReaders(1, kMatchTimeout));
}

TEST_CASE("A configuration for an implicitly created domain throws", "[participant][error]") {
  dds::Participant implicit(165, nullptr);  // CYCLONEDDS_URI (set to loopback above)
  try {
    dds::Participant p(165, dds::kLoopbackConfig);
    FAIL("no exception");
  } catch (const dds::Error& e) {
    CHECK(e.code() == DDS_RETCODE_PRECONDITION_NOT_MET);
    CHECK_THAT(std::string(e.what()), Catch::Contains(std::string(dds_strretcode(-e.code()))));
  }
}

TEST_CASE("A topic whose descriptor is not T's throws", "[error]") {
  dds::Participant p(166, dds::kLoopbackConfig);
  try {
    dds::Topic<shoal_ThrustCommand> t(p, "shoal/Wrong", &shoal_Measurement_desc);
    FAIL("no exception");
  } catch (const dds::Error& e) {
    CHECK(e.code() == DDS_RETCODE_BAD_PARAMETER);
    CHECK_THAT(std::string(e.what()), Catch::Contains("shoal::Measurement"));
  }
  // Topic names the wrapper does not own are Cyclone's to reject.
  CHECK_THROWS_AS(dds::Topic<shoal_ThrustCommand>(p, "bad name", &shoal_ThrustCommand_desc),
                  dds::Error);
}

// ===========================================================================
// QoS profiles and the topic table.

TEST_CASE("QoS profiles set what qos.hpp documents", "[qos]") {
  auto reliability = [](const dds::Qos& q) {
    dds_reliability_kind_t kind{};
    dds_duration_t blocking = 0;
    REQUIRE(dds_qget_reliability(q.get(), &kind, &blocking));
    return kind;
  };
  auto history = [](const dds::Qos& q) {
    dds_history_kind_t kind{};
    std::int32_t depth = 0;
    REQUIRE(dds_qget_history(q.get(), &kind, &depth));
    return std::pair{kind, depth};
  };
  auto durability = [](const dds::Qos& q) {
    dds_durability_kind_t kind{};
    REQUIRE(dds_qget_durability(q.get(), &kind));
    return kind;
  };
  using HK = std::pair<dds_history_kind_t, std::int32_t>;

  CHECK(reliability(dds::SensorStreamQos()) == DDS_RELIABILITY_BEST_EFFORT);
  CHECK(history(dds::SensorStreamQos()) == HK{DDS_HISTORY_KEEP_LAST, 1});
  CHECK(durability(dds::SensorStreamQos()) == DDS_DURABILITY_VOLATILE);

  CHECK(reliability(dds::LockstepStreamQos()) == DDS_RELIABILITY_RELIABLE);
  CHECK(history(dds::LockstepStreamQos()) == HK{DDS_HISTORY_KEEP_LAST, 8});
  CHECK(durability(dds::LockstepStreamQos()) == DDS_DURABILITY_VOLATILE);
  auto lease_of = [](const dds::Qos& q) {
    dds_liveliness_kind_t kind{};
    dds_duration_t lease = 0;
    REQUIRE(dds_qget_liveliness(q.get(), &kind, &lease));
    CHECK(kind == DDS_LIVELINESS_AUTOMATIC);
    return lease;
  };
  // A dead plant or drone is seen within the lease on the per-step streams,
  // a dead supervisor on the run control.
  CHECK(lease_of(dds::LockstepStreamQos()) == DDS_MSECS(500));
  CHECK(lease_of(dds::MakeQos(dds::Profile::kLockstepStream, {DDS_MSECS(200), 16})) ==
        DDS_MSECS(200));
  CHECK(lease_of(dds::RunControlQos()) == DDS_MSECS(500));
  CHECK(lease_of(dds::MakeQos(dds::Profile::kRunControl, {DDS_MSECS(300), 16})) == DDS_MSECS(300));

  CHECK(reliability(dds::CommandQos()) == DDS_RELIABILITY_RELIABLE);

  CHECK(reliability(dds::RunControlQos()) == DDS_RELIABILITY_RELIABLE);
  CHECK(history(dds::RunControlQos()) == HK{DDS_HISTORY_KEEP_LAST, 1});
  CHECK(durability(dds::RunControlQos()) == DDS_DURABILITY_TRANSIENT_LOCAL);

  const dds::Qos status = dds::StatusQos();
  CHECK(reliability(status) == DDS_RELIABILITY_RELIABLE);
  CHECK(history(status) == HK{DDS_HISTORY_KEEP_LAST, 1});
  CHECK(durability(status) == DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_liveliness_kind_t lkind{};
  dds_duration_t lease = 0;
  REQUIRE(dds_qget_liveliness(status.get(), &lkind, &lease));
  CHECK(lkind == DDS_LIVELINESS_AUTOMATIC);
  CHECK(lease == DDS_MSECS(500));
  const dds::Qos fast = dds::MakeQos(dds::Profile::kStatus, {DDS_MSECS(200), 16});
  REQUIRE(dds_qget_liveliness(fast.get(), &lkind, &lease));
  CHECK(lease == DDS_MSECS(200));

  CHECK(history(dds::RecordingQos()) == HK{DDS_HISTORY_KEEP_LAST, 2048});
  CHECK(history(dds::MakeQos(dds::Profile::kRecording, {DDS_MSECS(500), 64})) ==
        HK{DDS_HISTORY_KEEP_LAST, 64});
  CHECK(reliability(dds::RecordingQos()) == DDS_RELIABILITY_RELIABLE);
  // A supervisor attaching to a run in progress gets the writers' histories.
  CHECK(durability(dds::RecordingQos()) == DDS_DURABILITY_TRANSIENT_LOCAL);

  CHECK_THROWS_AS(dds::StatusQos(0), std::invalid_argument);
  CHECK_THROWS_AS(dds::RecordingQos(0), std::invalid_argument);

  // Copies are deep.
  dds::Qos a = dds::SensorStreamQos();
  dds::Qos b = a;
  b.Reliable();
  CHECK(reliability(a) == DDS_RELIABILITY_BEST_EFFORT);
  CHECK(reliability(b) == DDS_RELIABILITY_RELIABLE);
}

TEST_CASE("The topic table lists every IDL type once, consistent with TopicTraits", "[qos]") {
  REQUIRE(dds::kTopics.size() == shoal_idl_descriptor_count);
  std::set<std::string_view> names;
  std::set<std::string_view> types;
  for (const dds::TopicInfo& t : dds::kTopics) {
    names.insert(t.name);
    types.insert(t.type);
    CHECK(!t.rate.empty());
    CHECK(!t.why.empty());
  }
  CHECK(names.size() == dds::kTopics.size());
  for (std::size_t i = 0; i < shoal_idl_descriptor_count; ++i) {
    CHECK(types.count(shoal_idl_descriptors[i]->m_typename) == 1);
  }
  STATIC_REQUIRE(dds::TopicTraits<shoal_Measurement>::kProfile == dds::Profile::kLockstepStream);
  STATIC_REQUIRE(dds::TopicTraits<shoal_RunControl>::kProfile == dds::Profile::kRunControl);
  STATIC_REQUIRE(dds::TopicTraits<shoal_DroneStatus>::kProfile == dds::Profile::kStatus);
  STATIC_REQUIRE(dds::TopicTraits<shoal_ArmCommand>::kProfile == dds::Profile::kRunControl);
  STATIC_REQUIRE(dds::TopicTraits<shoal_RecorderStatus>::kProfile == dds::Profile::kStatus);
  CHECK(std::string_view(dds::TopicTraits<shoal_GroundTruth>::kDescriptor->m_typename) ==
        "shoal::GroundTruth");
  CHECK(dds::FindTopic("shoal/ThrustCommand")->type == "shoal::ThrustCommand");
  CHECK(dds::FindTopic("nope") == nullptr);
  const std::string table = dds::TopicTable();
  for (const dds::TopicInfo& t : dds::kTopics)
    CHECK_THAT(table, Catch::Contains(std::string(t.name)));
}

TEST_CASE("Status liveliness: the supervisor sees a drone's writer come and go", "[qos][status]") {
  const dds_domainid_t domain = 168;
  dds::Participant supervisor(domain, dds::kLoopbackConfig);
  dds::Topic<shoal_DroneStatus> sup_topic(supervisor);
  dds::Reader<shoal_DroneStatus> reader(supervisor, sup_topic);
  {
    dds::Participant drone(domain, dds::kLoopbackConfig);
    dds::Topic<shoal_DroneStatus> topic(drone);
    dds::Writer<shoal_DroneStatus> writer(drone, topic);
    REQUIRE(writer.WaitForReaders(1, kMatchTimeout));
    shoal_DroneStatus s{};
    s.drone_id = 2;
    s.state = shoal_DRONE_READY;
    REQUIRE(writer.Write(s) == DDS_RETCODE_OK);
    dds_liveliness_changed_status_t live{};
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    do {
      REQUIRE(reader.LivelinessChanged(live) == DDS_RETCODE_OK);
      if (live.alive_count == 1) break;
      std::this_thread::sleep_for(5ms);
    } while (std::chrono::steady_clock::now() < deadline);
    CHECK(live.alive_count == 1);
  }
  // A clean delete is seen at once (the writer unregisters).
  dds_liveliness_changed_status_t live{};
  const auto deadline = std::chrono::steady_clock::now() + 2s;
  do {
    REQUIRE(reader.LivelinessChanged(live) == DDS_RETCODE_OK);
    if (live.alive_count == 0) break;
    std::this_thread::sleep_for(5ms);
  } while (std::chrono::steady_clock::now() < deadline);
  CHECK(live.alive_count == 0);
  // The reader got the data and then the instance state change.
  dds::SampleBuffer<shoal_DroneStatus, 4> buf;
  const std::int32_t n = reader.TakeInto(buf);
  REQUIRE(n >= 1);
  CHECK(buf.info(0).valid_data);
  CHECK(buf[0].state == shoal_DRONE_READY);
}

TEST_CASE("A best-effort reader matches a reliable writer, not the reverse", "[qos]") {
  const dds_domainid_t domain = 171;
  dds::Participant p(domain, dds::kLoopbackConfig);
  dds::Participant q(domain, dds::kLoopbackConfig);
  dds::Topic<shoal_Measurement> tp(p);
  dds::Topic<shoal_Measurement> tq(q);
  // Realtime clock: the plant's reliable Measurement writer serves a drone
  // that reads best-effort, keep-last 1.
  dds::Writer<shoal_Measurement> reliable_writer(p, tp);  // LockstepStream from the topic
  dds::Reader<shoal_Measurement> sensor_reader(q, tq, dds::SensorStreamQos());
  CHECK(sensor_reader.WaitForWriters(1, kMatchTimeout));
  CHECK(reliable_writer.WaitForReaders(1, kMatchTimeout));
  // A best-effort writer never serves a reliable reader.
  dds::Writer<shoal_Measurement> best_effort_writer(p, tp, dds::SensorStreamQos());
  dds::Reader<shoal_Measurement> reliable_reader(q, tq);
  CHECK(reliable_reader.WaitForWriters(1, kMatchTimeout));  // the reliable writer
  std::this_thread::sleep_for(200ms);
  CHECK(reliable_reader.MatchedWriters() == 1);
  CHECK(best_effort_writer.MatchedReaders() == 1);  // only sensor_reader
}

// ===========================================================================
// Adapters.

TEST_CASE("Measurement adapters: domain -> IDL -> domain is exact", "[adapters]") {
  constexpr double kPeriod = 0.01;
  const shoal::Measurement m = FullDomainMeasurement(12345, kPeriod);
  dds::Sample<shoal_Measurement> idl;
  REQUIRE(dds::ToIdl(m, 3, 77, *idl) == dds::ConvertStatus::kOk);
  CHECK(idl->drone_id == 3);
  CHECK(idl->run_id == 77);
  CHECK(idl->stamp_ns == 123450000000LL);
  CHECK(idl->neighbours._length == 32);
  shoal::Measurement back;
  REQUIRE(dds::FromIdl(*idl, kPeriod, back) == dds::ConvertStatus::kOk);
  CheckDomainMeasurement(m, back);
  // The sample time comes from the step, not from the rounded stamp.
  CHECK_SAME(back.t_s, 12345 * kPeriod);

  // Non-finite values pass bit-exact (the control law rejects them).
  shoal::Measurement odd = m;
  odd.psi = std::numeric_limits<double>::quiet_NaN();
  odd.nu.x() = -std::numeric_limits<double>::infinity();
  odd.n_neighbours = 1;
  odd.n_obstacles = 0;
  odd.n_acoustic = 0;
  REQUIRE(dds::ToIdl(odd, 3, 77, *idl) == dds::ConvertStatus::kOk);  // reuses the buffers
  REQUIRE(dds::FromIdl(*idl, kPeriod, back) == dds::ConvertStatus::kOk);
  CHECK_SAME(back.psi, odd.psi);
  CHECK_SAME(back.nu.x(), odd.nu.x());
  CHECK(back.n_neighbours == 1);
  CHECK(back.n_obstacles == 0);

  // Without a period, the time comes from the stamp.
  REQUIRE(dds::FromIdl(*idl, 0.0, back) == dds::ConvertStatus::kOk);
  CHECK(back.t_s == 123.45);

  // Bad times and counts are reported, never undefined.
  odd.own_stamp_s = std::numeric_limits<double>::infinity();
  CHECK(dds::ToIdl(odd, 3, 77, *idl) == dds::ConvertStatus::kBadTime);
  CHECK(idl->stamp_ns == 0);
  odd.own_stamp_s = 1.0;
  odd.n_neighbours = 33;
  CHECK(dds::ToIdl(odd, 3, 77, *idl) == dds::ConvertStatus::kTooManyElements);
  CHECK(idl->neighbours._length == 32);
  idl->acoustic._length = 9;  // only a locally built sample can do this
  idl->acoustic._buffer = dds::ReserveSequence(idl->acoustic, 9);
  CHECK(dds::FromIdl(*idl, kPeriod, back) == dds::ConvertStatus::kTooManyElements);
  CHECK(back.n_acoustic == shoal::kMaxAcoustic);
}

using shoal::AcousticMessage;
using shoal::kModeDisarmed;
using shoal::kModeShrunk;
using shoal::OnboardOutput;
using shoal::Vector2d;
using shoal::Vector3d;

TEST_CASE("GroundTruth adapters: domain -> IDL -> domain is exact, 64 vehicles at most",
          "[adapters]") {
  Gen g;
  std::vector<dds::TruthRecord> vehicles(3);
  for (dds::TruthRecord& v : vehicles) {
    v.id = g.I();
    v.state.eta = Vector3d(g.D(), g.D(), g.D());
    v.state.nu = Vector3d(g.D(), g.D(), g.D());
    v.state.z = g.D();
    v.state.phi = g.D();
    v.state.theta = g.D();
    v.state.w = g.D();
    v.tau_applied = Vector3d(g.D(), g.D(), g.D());
    v.tau_applied_z = g.D();
  }
  vehicles[1].state.eta[2] = std::numeric_limits<double>::quiet_NaN();  // passes bit-exact
  dds::Sample<shoal_GroundTruth> idl;
  REQUIRE(dds::ToIdl(vehicles, 4321, 43.21, 9, *idl) == dds::ConvertStatus::kOk);
  CHECK(idl->run_id == 9);
  CHECK(idl->step == 4321);
  CHECK(idl->stamp_ns == 43210000000LL);
  REQUIRE(idl->vehicles._length == 3);
  std::vector<dds::TruthRecord> back;
  dds::FromIdl(*idl, back);
  REQUIRE(back.size() == 3);
  for (size_t i = 0; i < 3; ++i) {
    CHECK(back[i].id == vehicles[i].id);
    for (int k = 0; k < 3; ++k) {
      CHECK_SAME(back[i].state.eta[k], vehicles[i].state.eta[k]);
      CHECK_SAME(back[i].state.nu[k], vehicles[i].state.nu[k]);
      CHECK_SAME(back[i].tau_applied[k], vehicles[i].tau_applied[k]);
    }
    CHECK_SAME(back[i].state.z, vehicles[i].state.z);
    CHECK_SAME(back[i].state.phi, vehicles[i].state.phi);
    CHECK_SAME(back[i].state.theta, vehicles[i].state.theta);
    CHECK_SAME(back[i].state.w, vehicles[i].state.w);
    CHECK_SAME(back[i].tau_applied_z, vehicles[i].tau_applied_z);
  }
  // More vehicles than the IDL holds: truncated and said; a bad time said.
  std::vector<dds::TruthRecord> many(shoal_MAX_VEHICLES + 1);
  CHECK(dds::ToIdl(many, 1, 0.01, 9, *idl) == dds::ConvertStatus::kTooManyElements);
  CHECK(idl->vehicles._length == shoal_MAX_VEHICLES);
  dds::FromIdl(*idl, back);
  CHECK(back.size() == shoal_MAX_VEHICLES);
  // Both wrong: the first (the time) is said.
  CHECK(dds::ToIdl(many, 1, std::numeric_limits<double>::quiet_NaN(), 9, *idl) ==
        dds::ConvertStatus::kBadTime);
  CHECK(dds::ToIdl(vehicles, 1, std::numeric_limits<double>::infinity(), 9, *idl) ==
        dds::ConvertStatus::kBadTime);
  CHECK(idl->stamp_ns == 0);
  dds::FromIdl(*idl, back);  // shrinks back to the sample
  CHECK(back.size() == 3);
}

TEST_CASE("ThrustCommand adapters: domain -> IDL -> domain is exact", "[adapters]") {
  constexpr double kPeriod = 0.01;
  dds::ThrustCommand c;
  c.step = 777;
  c.t_s = 777 * kPeriod;
  c.tau = Vector3d(12.5, -3.25, std::numeric_limits<double>::infinity());
  c.tau_z = -4.0;
  c.valid = true;
  c.measurement_stamp_ns = 7770000123;
  c.acoustic_sent = 41;
  shoal_ThrustCommand idl{};
  REQUIRE(dds::ToIdl(c, 5, 99, idl) == dds::ConvertStatus::kOk);
  CHECK(idl.drone_id == 5);
  CHECK(idl.run_id == 99);
  CHECK(idl.stamp_ns == 7770000000LL);
  dds::ThrustCommand back;
  dds::FromIdl(idl, kPeriod, back);
  CHECK(back.step == c.step);
  CHECK_SAME(back.t_s, c.t_s);
  for (int k = 0; k < 3; ++k) CHECK_SAME(back.tau[k], c.tau[k]);
  CHECK_SAME(back.tau_z, c.tau_z);
  CHECK(back.valid);
  CHECK(back.measurement_stamp_ns == c.measurement_stamp_ns);
  CHECK(back.acoustic_sent == 41);
  dds::FromIdl(idl, 0.0, back);  // no period: the stamp's time
  CHECK(back.t_s == 7.77);
  c.t_s = std::numeric_limits<double>::quiet_NaN();
  CHECK(dds::ToIdl(c, 5, 99, idl) == dds::ConvertStatus::kBadTime);
}

TEST_CASE("AcousticOut adapters: the sender, send time and scale come through", "[adapters]") {
  const AcousticMessage m{3, 12.345678901, 0.625};
  shoal_AcousticOut idl{};
  REQUIRE(dds::ToIdl(m, 1234, 3, 8, idl) == dds::ConvertStatus::kOk);
  CHECK(idl.drone_id == 3);
  CHECK(idl.run_id == 8);
  CHECK(idl.step == 1234);
  CHECK(idl.sent_ns == 12345678901LL);
  CHECK(idl.stamp_ns == idl.sent_ns);  // written when handed to the modem
  AcousticMessage back;
  dds::FromIdl(idl, back);
  CHECK(back.from == 3);
  CHECK(back.sent_s == 12.345678901);
  CHECK_SAME(back.formation_scale, 0.625);
  const AcousticMessage bad{3, -std::numeric_limits<double>::infinity(), 0.5};
  CHECK(dds::ToIdl(bad, 1, 3, 8, idl) == dds::ConvertStatus::kBadTime);
}

TEST_CASE(
    "DroneTelemetry adapters: every term, u_oa included, the formation offset and the counters "
    "come through",
    "[adapters]") {
  constexpr double kPeriod = 0.01;
  Gen g;
  dds::TelemetryReport r;
  r.step = 2500;
  r.t_s = 2500 * kPeriod;
  OnboardOutput& o = r.out;
  o.tau = Vector3d(g.D(), g.D(), g.D());
  o.terms.u_c = Vector3d(g.D(), g.D(), g.D());
  o.terms.u_nn = Vector3d(g.D(), g.D(), g.D());
  o.terms.u_r = Vector3d(g.D(), g.D(), g.D());
  o.terms.u_ca = Vector3d(g.D(), g.D(), g.D());
  o.terms.u_oa = Vector3d(g.D(), g.D(), g.D());
  for (int k = 0; k < 6; ++k) o.terms.e[k] = g.D();
  o.terms.c = g.D();
  o.terms.w_norm = g.D();
  o.terms.s = g.D();
  o.formation_scale = 0.5;
  o.detour_active = true;
  o.mode = kModeShrunk | kModeDisarmed;
  o.oldest_observation_age_s = g.D();
  o.neighbours_used = 7;
  o.tau_z = g.D();
  o.e_z = g.D();
  o.delta = Vector2d(g.D(), g.D());
  o.delta_z = g.D();
  r.measurements = 2501;
  r.foreign_measurements = 2;
  r.rejected_samples = 3;
  shoal_DroneTelemetry idl{};
  REQUIRE(dds::ToIdl(r, 4, 55, idl) == dds::ConvertStatus::kOk);
  CHECK(idl.drone_id == 4);
  CHECK(idl.run_id == 55);
  CHECK(idl.stamp_ns == 25000000000LL);
  dds::TelemetryReport back;
  dds::FromIdl(idl, kPeriod, back);
  CHECK(back.step == 2500);
  CHECK_SAME(back.t_s, r.t_s);
  const OnboardOutput& b = back.out;
  for (int k = 0; k < 3; ++k) {
    CHECK_SAME(b.tau[k], o.tau[k]);
    CHECK_SAME(b.terms.tau[k], o.tau[k]);  // the command as sent
    CHECK_SAME(b.terms.u_c[k], o.terms.u_c[k]);
    CHECK_SAME(b.terms.u_nn[k], o.terms.u_nn[k]);
    CHECK_SAME(b.terms.u_r[k], o.terms.u_r[k]);
    CHECK_SAME(b.terms.u_ca[k], o.terms.u_ca[k]);
    CHECK_SAME(b.terms.u_oa[k], o.terms.u_oa[k]);
  }
  for (int k = 0; k < 6; ++k) CHECK_SAME(b.terms.e[k], o.terms.e[k]);
  CHECK_SAME(b.terms.c, o.terms.c);
  CHECK_SAME(b.terms.w_norm, o.terms.w_norm);
  CHECK_SAME(b.terms.s, o.terms.s);
  CHECK(b.formation_scale == 0.5);
  CHECK(b.detour_active);
  CHECK(b.mode == (kModeShrunk | kModeDisarmed));
  CHECK_SAME(b.oldest_observation_age_s, o.oldest_observation_age_s);
  CHECK(b.neighbours_used == 7);
  CHECK_SAME(b.tau_z, o.tau_z);
  CHECK_SAME(b.e_z, o.e_z);
  CHECK_SAME(b.delta.x(), o.delta.x());
  CHECK_SAME(b.delta.y(), o.delta.y());
  CHECK_SAME(b.delta_z, o.delta_z);
  CHECK_SAME(idl.delta[0], o.delta.x());  // x north, y east: the order of the domain vector
  CHECK_SAME(idl.delta[1], o.delta.y());
  CHECK(back.measurements == 2501);
  CHECK(back.foreign_measurements == 2);
  CHECK(back.rejected_samples == 3);
  r.t_s = std::numeric_limits<double>::infinity();
  CHECK(dds::ToIdl(r, 4, 55, idl) == dds::ConvertStatus::kBadTime);
}

TEST_CASE("ns <-> s conversion: nanosecond exact on the step grid", "[adapters]") {
  bool ok = true;
  CHECK(dds::NsFromSeconds(0.1, ok) == 100000000);
  CHECK(dds::NsFromSeconds(-2.5e-9, ok) == -3);  // llround: half away from zero
  CHECK(ok);
  for (std::uint64_t k = 0; k < 100000; k += 7) {
    const double t = static_cast<double>(k) * 0.01;
    const std::int64_t ns = dds::NsFromSeconds(t, ok);
    CHECK(ns == static_cast<std::int64_t>(k) * 10000000);
    CHECK(std::fabs(dds::SecondsFromNs(ns) - t) <= 0.5e-9);
  }
  CHECK(ok);
  dds::NsFromSeconds(std::nan(""), ok);
  CHECK_FALSE(ok);
  ok = true;
  dds::NsFromSeconds(1e10, ok);  // 317 years
  CHECK_FALSE(ok);
}

TEST_CASE("Measurement adapters through DDS, partition drone/<id>", "[adapters][roundtrip]") {
  constexpr double kPeriod = 0.01;
  const dds_domainid_t domain = 169;
  dds::Participant plant(domain, dds::kLoopbackConfig);
  dds::Participant drone(domain, dds::kLoopbackConfig);
  dds::Topic<shoal_Measurement> plant_topic(plant);
  dds::Topic<shoal_Measurement> drone_topic(drone);
  dds::Publisher pub(plant, {dds::DronePartition(1)});
  dds::Subscriber sub(drone, {dds::DronePartition(1)});
  dds::Writer<shoal_Measurement> w(pub, plant_topic);
  dds::Reader<shoal_Measurement> r(sub, drone_topic);
  REQUIRE(w.WaitForReaders(1, kMatchTimeout));
  REQUIRE(r.WaitForWriters(1, kMatchTimeout));
  dds::WaitSet ws(drone);
  dds::ReadCondition data(r);
  ws.Attach(data, 1);

  dds::Sample<shoal_Measurement> out;
  dds::Sample<shoal_Measurement> in;
  for (std::uint64_t step = 0; step < 20; ++step) {
    const shoal::Measurement m = FullDomainMeasurement(step, kPeriod);
    REQUIRE(dds::ToIdl(m, 1, 5, *out) == dds::ConvertStatus::kOk);
    REQUIRE(w.Write(*out) == DDS_RETCODE_OK);
    REQUIRE(ws.Wait(DDS_SECS(5)) >= 1);
    REQUIRE(r.TakeOne(in) == 1);
    shoal::Measurement got;
    REQUIRE(dds::FromIdl(*in, kPeriod, got) == dds::ConvertStatus::kOk);
    CheckDomainMeasurement(m, got);
  }
}

// ===========================================================================
// Sample memory: run under valgrind by ctest entry dds_test_valgrind.

TEST_CASE("10,000 full Measurements written and taken without leaks", "[leak]") {
  dds_domainid_t domain = 170;
  if (const char* env = std::getenv("SHOAL_DDS_LEAK_DOMAIN")) {
    domain = static_cast<dds_domainid_t>(std::strtoul(env, nullptr, 10));
  }
  constexpr double kPeriod = 0.01;
  constexpr int kSamples = 10000;
  dds::Participant p(domain, dds::kLoopbackConfig);
  dds::Topic<shoal_Measurement> topic(p);
  dds::Publisher pub(p, {dds::DronePartition(7)});
  dds::Subscriber sub(p, {dds::DronePartition(7)});
  dds::Writer<shoal_Measurement> w(pub, topic);
  dds::Reader<shoal_Measurement> r(sub, topic);
  REQUIRE(w.WaitForReaders(1, kMatchTimeout));
  dds::WaitSet ws(p);
  dds::ReadCondition data(r);
  ws.Attach(data, 1);

  shoal::Measurement m = FullDomainMeasurement(0, kPeriod);
  dds::Sample<shoal_Measurement> out;  // writer side, buffers reserved once
  dds::Sample<shoal_Measurement> in;   // reader side, buffers reused
  auto buffer = std::make_unique<dds::SampleBuffer<shoal_Measurement, 4>>();
  int bad = 0;
  int taken = 0;
  for (int k = 0; k < kSamples; ++k) {
    m.step = static_cast<std::uint64_t>(k);
    m.t_s = k * kPeriod;
    m.neighbours[static_cast<std::size_t>(k % shoal::kMaxNeighbours)].p_ij_b.x() = k;
    m.n_acoustic = k % (shoal::kMaxAcoustic + 1);  // sequences shrink and grow
    if (dds::ToIdl(m, 7, 1, *out) != dds::ConvertStatus::kOk) ++bad;
    if (w.Write(*out) != DDS_RETCODE_OK) ++bad;

    std::int32_t n = 0;
    if (k % 100 == 99) {
      // A fresh sample each time: allocates, and must free, its buffers.
      dds::Sample<shoal_Measurement> fresh;
      for (int tries = 0; tries < 100 && n == 0; ++tries) {
        n = r.TakeOne(fresh);
        if (n == 0) (void)ws.Wait(DDS_MSECS(100));
      }
      if (n == 1 && (fresh->step != m.step ||
                     fresh->acoustic._length != static_cast<std::uint32_t>(m.n_acoustic)))
        ++bad;
    } else if (k % 100 == 49) {
      for (int tries = 0; tries < 100 && n == 0; ++tries) {
        n = r.TakeInto(*buffer);
        if (n == 0) (void)ws.Wait(DDS_MSECS(100));
      }
      if (n == 1 && (*buffer)[0].step != m.step) ++bad;
      if (k % 1000 == 549) buffer = std::make_unique<dds::SampleBuffer<shoal_Measurement, 4>>();
    } else {
      for (int tries = 0; tries < 100 && n == 0; ++tries) {
        n = r.TakeOne(in);
        if (n == 0) (void)ws.Wait(DDS_MSECS(100));
      }
      if (n == 1) {
        shoal::Measurement back;
        if (dds::FromIdl(*in, kPeriod, back) != dds::ConvertStatus::kOk) ++bad;
        if (back.step != m.step || !SameBits(back.t_s, m.t_s) || back.n_acoustic != m.n_acoustic ||
            back.n_neighbours != shoal::kMaxNeighbours ||
            back.neighbours[static_cast<std::size_t>(k % shoal::kMaxNeighbours)].p_ij_b.x() != k) {
          ++bad;
        }
      }
    }
    if (n == 1) ++taken;
  }
  CHECK(bad == 0);
  CHECK(taken == kSamples);
}
