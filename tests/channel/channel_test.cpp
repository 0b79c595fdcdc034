// SPDX-License-Identifier: Apache-2.0
#include "channel/channel.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <vector>

using namespace shoal::channel;

namespace {

struct LossRuns {
  double rate = 0.0;
  double mean_burst = 0.0;
  long bursts = 0;
};

LossRuns Measure(const LossSpec& spec, long n, std::uint64_t seed) {
  LossProcess p(spec, seed);
  long lost = 0, bursts = 0, run = 0;
  for (long k = 0; k < n; ++k) {
    if (p.Drop()) {
      ++lost;
      ++run;
    } else if (run > 0) {
      ++bursts;
      run = 0;
    }
  }
  if (run > 0) ++bursts;
  return {static_cast<double>(lost) / n, bursts ? static_cast<double>(lost) / bursts : 0.0, bursts};
}

}  // namespace

TEST_CASE("a transparent link delivers every sample at the time it was produced", "[channel]") {
  Link link(LinkSpec{}, 1);
  REQUIRE(LinkSpec{}.transparent());
  for (int k = 0; k < 1000; ++k) {
    const double t = 0.01 * k;
    const auto at = link.Offer(t);
    REQUIRE(at.has_value());
    REQUIRE(*at == t);
  }
  CHECK(link.stats().delivered == 1000);
  CHECK(link.stats().lost == 0);
}

TEST_CASE("Bernoulli loss: rate and burst length match within 4 sigma", "[channel][statistics]") {
  const long n = 200000;
  for (double p : {0.1, 0.3, 0.5}) {
    const LossRuns m = Measure(LossSpec{p, 0.0}, n, 7);
    const double sigma = std::sqrt(p * (1 - p) / n);
    CHECK(std::abs(m.rate - p) < 4 * sigma);
    // Independent losses: runs are geometric with mean 1 / (1 - p), variance p / (1 - p)^2.
    const double b = 1.0 / (1.0 - p);
    const double sigma_b = std::sqrt(p / ((1 - p) * (1 - p)) / static_cast<double>(m.bursts));
    CHECK(std::abs(m.mean_burst - b) < 4 * sigma_b);
  }
}

TEST_CASE("Gilbert-Elliott loss: rate and mean burst length match within 4 sigma",
          "[channel][statistics]") {
  const long n = 400000;
  for (auto [p, b] : {std::pair{0.1, 2.0}, std::pair{0.3, 5.0}, std::pair{0.5, 10.0}}) {
    const LossRuns m = Measure(LossSpec{p, b}, n, 11);
    // The chain's samples are correlated: the variance of the mean loss grows
    // by (1 + lambda) / (1 - lambda), lambda = 1 - P(g->b) - P(b->g).
    const double r = 1.0 / b, q = p / (b * (1 - p));
    const double lambda = 1.0 - q - r;
    const double sigma = std::sqrt(p * (1 - p) / n * (1 + lambda) / (1 - lambda));
    CHECK(std::abs(m.rate - p) < 4 * sigma);
    // Bursts are geometric with mean b, variance b^2 - b.
    const double sigma_b = std::sqrt((b * b - b) / static_cast<double>(m.bursts));
    CHECK(std::abs(m.mean_burst - b) < 4 * sigma_b);
  }
}

TEST_CASE("losses are reproducible from the seed", "[channel]") {
  LossProcess a(LossSpec{0.3, 4.0}, 42), b(LossSpec{0.3, 4.0}, 42), c(LossSpec{0.3, 4.0}, 43);
  bool differs = false;
  for (int k = 0; k < 2000; ++k) {
    const bool da = a.Drop();
    REQUIRE(da == b.Drop());
    differs = differs || da != c.Drop();
  }
  CHECK(differs);
  CHECK(LinkSeed(1, 0, 2, 3) != LinkSeed(1, 0, 3, 2));
  CHECK(LinkSeed(1, 0, 2, 3) != LinkSeed(2, 0, 2, 3));
  CHECK(LinkSeed(1, 0, 2, 3) == LinkSeed(1, 0, 2, 3));
}

TEST_CASE("delay and jitter: never negative, bounded, in order unless reordering is allowed",
          "[channel]") {
  LinkSpec s;
  s.delay_s = 0.05;
  s.jitter_s = 0.2;  // much larger than the 10 ms sample spacing
  Link fifo(s, 3);
  double last = -1.0;
  for (int k = 0; k < 5000; ++k) {
    const double t = 0.01 * k;
    const auto at = fifo.Offer(t);
    REQUIRE(at.has_value());
    REQUIRE(*at >= t + s.delay_s);
    REQUIRE(*at >= last);  // never overtakes
    REQUIRE(*at <= std::max(last, t + s.delay_s + s.jitter_s));
    last = *at;
  }
  s.reorder = true;
  Link loose(s, 3);
  int overtaken = 0;
  last = -1.0;
  for (int k = 0; k < 5000; ++k) {
    const double t = 0.01 * k;
    const double at = *loose.Offer(t);
    REQUIRE(at >= t + s.delay_s);
    REQUIRE(at <= t + s.delay_s + s.jitter_s);
    overtaken += at < last;
    last = std::max(last, at);
  }
  CHECK(overtaken > 100);
}

TEST_CASE("update rate: samples faster than the rate are not sent", "[channel]") {
  LinkSpec s;
  s.rate_hz = 20.0;
  Link link(s, 1);
  int passed = 0;
  std::vector<double> times;
  for (int k = 0; k < 1000; ++k) {
    const auto at = link.Offer(0.01 * k);  // 100 Hz offered
    if (at) times.push_back(*at);
  }
  passed = static_cast<int>(times.size());
  CHECK(passed == 200);
  for (size_t k = 1; k < times.size(); ++k) CHECK(times[k] - times[k - 1] == Approx(0.05));
  CHECK(link.stats().rate_limited == 800);
}

TEST_CASE("acoustic latency: propagation at the speed of sound plus air time", "[channel]") {
  AcousticSpec a;
  CHECK(a.Latency(150.0) == Approx(0.1));
  a.bit_rate_bps = 256.0;
  a.message_bytes = 32;
  CHECK(a.Latency(150.0) == Approx(1.1));
  CHECK(a.Latency(0.0) == Approx(1.0));
}

TEST_CASE("bad channel settings are errors naming the field", "[channel][validation]") {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(message([] {
               LossSpec{1.0, 0.0}.Validate("channel.camera");
             }),
             Catch::Contains("channel.camera.loss"));
  CHECK_THAT(message([] { LossSpec{0.5, 0.5}.Validate("c"); }), Catch::Contains("c.burst_length"));
  // 90 % loss with bursts of 2 would need P(good -> bad) > 1: bursts of at least 9.
  CHECK_THAT(message([] { LossSpec{0.9, 2.0}.Validate("c"); }), Catch::Contains("too short"));
  CHECK_THAT(message([] {
               LinkSpec s;
               s.delay_s = -0.1;
               s.Validate("c");
             }),
             Catch::Contains("c.delay_s"));
  CHECK_THAT(message([] {
               LinkSpec s;
               s.jitter_s = std::nan("");
               s.Validate("c");
             }),
             Catch::Contains("c.jitter_s"));
  CHECK_THAT(message([] {
               AcousticSpec a;
               a.sound_speed_mps = 0;
               a.Validate("a");
             }),
             Catch::Contains("a.sound_speed_mps"));
  CHECK(message([] { LossSpec{0.3, 5.0}.Validate("c"); }) == "no error");
}
