// SPDX-License-Identifier: Apache-2.0
// The edge checks of received samples and their counts (common/dds/rejects),
// and the lockstep window against the recorder (common/dds/recorder_window).
#include "dds/rejects.hpp"

#include <catch2/catch.hpp>
#include <limits>

#include "dds/recorder_window.hpp"

namespace dds = shoal::dds;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// A plausible measurement: fresh own state, one neighbour, an obstacle,
/// a passage, the leader's fix and reference, an acoustic message, a lost id.
shoal::Measurement Good() {
  shoal::Measurement m;
  m.t_s = m.own_stamp_s = 12.0;
  m.psi = 0.3;
  m.nu = shoal::Vector3d(0.2, -0.05, 0.1);
  m.n_neighbours = 1;
  m.neighbours[0] = {2, shoal::Vector2d(3, -4), 0.1, shoal::Vector2d(0.1, 0.0), 0.0, 11.95};
  m.n_obstacles = 1;
  m.obstacles[0] = {shoal::Vector2d(10, 1), 0.25};
  m.passage = {true, 8.0, 2.0, 5.0, 9.0};
  m.has_fix = true;
  m.eta = shoal::Vector3d(1, 2, 0.3);
  m.has_reference = true;
  m.reference.v_n = shoal::Vector2d(0.2, 0.0);
  m.n_acoustic = 1;
  m.acoustic[0] = {1, 11.5, 0.75};
  m.n_lost = 1;
  m.lost[0] = 3;
  return m;
}

}  // namespace

TEST_CASE("CheckMeasurement: a plausible sample passes, every bad field is named", "[rejects]") {
  CHECK_FALSE(dds::CheckMeasurement(Good()).has_value());
  // Spins as fast as an unstable controller makes a BlueROV-1 spin: still plausible.
  shoal::Measurement spin = Good();
  spin.nu[2] = 57.0;
  CHECK_FALSE(dds::CheckMeasurement(spin).has_value());

  struct Case {
    const char* what;
    void (*spoil)(shoal::Measurement&);
    dds::Reject expected;
  };
  const Case cases[] = {
      {"own heading NaN", [](shoal::Measurement& m) { m.psi = kNaN; }, dds::Reject::kNonFinite},
      {"own stamp inf", [](shoal::Measurement& m) { m.own_stamp_s = kInf; },
       dds::Reject::kNonFinite},
      {"surge 1000 m/s", [](shoal::Measurement& m) { m.nu[0] = 1e3; }, dds::Reject::kOutOfRange},
      {"yaw rate 500 rad/s", [](shoal::Measurement& m) { m.nu[2] = -500.0; },
       dds::Reject::kOutOfRange},
      {"neighbour position NaN", [](shoal::Measurement& m) { m.neighbours[0].p_ij_b.x() = kNaN; },
       dds::Reject::kNonFinite},
      {"neighbour 1e7 m away", [](shoal::Measurement& m) { m.neighbours[0].p_ij_b.y() = 1e7; },
       dds::Reject::kOutOfRange},
      {"obstacle radius negative", [](shoal::Measurement& m) { m.obstacles[0].radius = -1.0; },
       dds::Reject::kOutOfRange},
      {"passage width 0", [](shoal::Measurement& m) { m.passage.width = 0.0; },
       dds::Reject::kOutOfRange},
      {"passage length NaN", [](shoal::Measurement& m) { m.passage.length = kNaN; },
       dds::Reject::kNonFinite},
      {"fix NaN", [](shoal::Measurement& m) { m.eta[1] = kNaN; }, dds::Reject::kNonFinite},
      {"reference at 100 m/s", [](shoal::Measurement& m) { m.reference.v_n.x() = 100.0; },
       dds::Reject::kOutOfRange},
      {"acoustic scale 7", [](shoal::Measurement& m) { m.acoustic[0].formation_scale = 7.0; },
       dds::Reject::kOutOfRange},
      {"acoustic scale 0", [](shoal::Measurement& m) { m.acoustic[0].formation_scale = 0.0; },
       dds::Reject::kOutOfRange},
      {"lost id 0", [](shoal::Measurement& m) { m.lost[0] = 0; }, dds::Reject::kOutOfRange},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    shoal::Measurement m = Good();
    c.spoil(m);
    const auto why = dds::CheckMeasurement(m);
    REQUIRE(why.has_value());
    CHECK(*why == c.expected);
  }
  // Fields that are not in use are not judged: no fix, no passage.
  shoal::Measurement unused = Good();
  unused.has_fix = false;
  unused.eta[0] = kNaN;
  unused.passage.valid = false;
  unused.passage.width = kNaN;
  CHECK_FALSE(dds::CheckMeasurement(unused).has_value());
}

TEST_CASE("CheckCommand, CheckAcoustic, CheckTelemetry", "[rejects]") {
  shoal_ThrustCommand c{};
  c.step = 10;
  c.tau_x = 100.0;  // beyond tau_max: saturated by the plant, not rejected
  CHECK_FALSE(dds::CheckCommand(c, 10).has_value());
  CHECK_FALSE(dds::CheckCommand(c, 11).has_value());           // late: the plant counts it late
  CHECK(dds::CheckCommand(c, 9) == dds::Reject::kOutOfRange);  // from the future
  c.tau_n = kNaN;
  CHECK(dds::CheckCommand(c, 10) == dds::Reject::kNonFinite);

  shoal_AcousticOut a{};
  a.formation_scale = 1.0;
  CHECK_FALSE(dds::CheckAcoustic(a).has_value());
  a.formation_scale = 1.5;
  CHECK(dds::CheckAcoustic(a) == dds::Reject::kOutOfRange);
  a.formation_scale = -kInf;
  CHECK(dds::CheckAcoustic(a) == dds::Reject::kNonFinite);

  shoal_DroneTelemetry t{};
  t.formation_scale = 0.6;
  CHECK_FALSE(dds::CheckTelemetry(t).has_value());
  t.w_norm = kNaN;
  CHECK(dds::CheckTelemetry(t) == dds::Reject::kNonFinite);
  t.w_norm = 1.0;
  t.formation_scale = 0.0;
  CHECK(dds::CheckTelemetry(t) == dds::Reject::kOutOfRange);
}

TEST_CASE("CheckRecorderStatus: a recorder cannot claim steps not yet published", "[rejects]") {
  shoal_RecorderStatus r{};
  r.recorded_steps = 0;
  CHECK_FALSE(dds::CheckRecorderStatus(r, 0).has_value());
  r.recorded_steps = 500;
  CHECK_FALSE(dds::CheckRecorderStatus(r, 500).has_value());
  CHECK(dds::CheckRecorderStatus(r, 499) == dds::Reject::kOutOfRange);
  r.recorded_steps = ~0ull;  // a forged "everything recorded"
  CHECK(dds::CheckRecorderStatus(r, 30000) == dds::Reject::kOutOfRange);
}

TEST_CASE("RecorderWindow: lockstep keeps within the window of the recorder", "[recorder]") {
  dds::RecorderWindow w(100);
  SECTION("no recorder yet: nothing to wait for") {
    CHECK_FALSE(w.present());
    CHECK_FALSE(w.MustWait(1'000'000));
  }
  SECTION("steps up to recorded + window - 1 go; the next one waits") {
    w.Note(0);
    CHECK(w.present());
    CHECK_FALSE(w.MustWait(99));
    CHECK(w.MustWait(100));
    w.Note(1);
    CHECK_FALSE(w.MustWait(100));
    CHECK(w.MustWait(101));
  }
  SECTION("progress is monotone: an older (reordered) status does not pull it back") {
    w.Note(500);
    w.Note(300);
    CHECK(w.recorded() == 500);
    CHECK_FALSE(w.MustWait(599));
  }
  SECTION("a recorder that is gone is not waited for; a new one starts where it says") {
    w.Note(500);
    w.Forget();
    CHECK_FALSE(w.present());
    CHECK_FALSE(w.MustWait(10'000));
    w.Note(200);  // an attached recorder, from the writers' history
    CHECK(w.recorded() == 200);
    CHECK(w.MustWait(300));
  }
  SECTION("given up on a stuck recorder: no waiting until it moves again") {
    w.Note(10);
    CHECK(w.MustWait(110));
    w.GiveUp();
    CHECK_FALSE(w.MustWait(5000));
    w.Note(10);  // the same progress: still stuck
    CHECK_FALSE(w.MustWait(5000));
    w.Note(11);
    CHECK(w.MustWait(5000));
    CHECK_FALSE(w.MustWait(110));
  }
  SECTION("the default window is half the writers' recording history") {
    CHECK(dds::RecorderWindow().window() == dds::kDefaultRecordingDepth / 2);
    CHECK(dds::RecorderWindow(0).window() == 1);
  }
}

TEST_CASE("RejectCounts: counts by reason, logs the first 3 and every 1000th", "[rejects]") {
  dds::RejectCounts r;
  CHECK(r.total() == 0);
  CHECK(r.Text() == "none");
  int logged = 0;
  for (int k = 0; k < 2500; ++k) logged += r.Note(dds::Reject::kNonFinite) ? 1 : 0;
  CHECK(logged == 3 + 2);  // 1, 2, 3, 1000, 2000
  CHECK(r.Note(dds::Reject::kRunId));
  CHECK(r.count(dds::Reject::kNonFinite) == 2500);
  CHECK(r.count(dds::Reject::kRunId) == 1);
  CHECK(r.count(dds::Reject::kSender) == 0);
  CHECK(r.total() == 2501);
  CHECK(r.Text() == "1 of another run, 2500 non-finite");
  r.Clear();
  CHECK(r.total() == 0);
  for (int k = 0; k < dds::kRejectReasons; ++k)
    CHECK_FALSE(dds::RejectName(static_cast<dds::Reject>(k)).empty());
}
