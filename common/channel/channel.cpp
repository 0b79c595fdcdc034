// SPDX-License-Identifier: Apache-2.0
#include "channel/channel.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace shoal::channel {
namespace {

[[noreturn]] void Fail(const std::string& where, const std::string& field, const std::string& what,
                       double value) {
  std::ostringstream m;
  m << where << "." << field << ": " << what << ", got " << value;
  throw std::invalid_argument(m.str());
}

void NonNegativeFinite(double v, const std::string& where, const std::string& field, double max) {
  if (!std::isfinite(v)) Fail(where, field, "must be a finite number", v);
  if (v < 0.0) Fail(where, field, "must not be negative", v);
  if (v > max) {
    std::ostringstream what;
    what << "must be at most " << max;
    Fail(where, field, what.str(), v);
  }
}

/// SplitMix64: a well-mixed 64-bit value from a counter.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

void LossSpec::Validate(const std::string& where) const {
  if (!std::isfinite(rate) || rate < 0.0 || rate >= 1.0) {
    Fail(where, "loss", "must be in [0, 1)", rate);
  }
  if (!std::isfinite(burst_length) || burst_length < 0.0) {
    Fail(where, "burst_length", "must be 0 (independent losses) or at least 1", burst_length);
  }
  if (burst_length > 0.0) {
    if (burst_length < 1.0) {
      Fail(where, "burst_length", "must be 0 (independent losses) or at least 1", burst_length);
    }
    if (rate > 0.0 && rate / (burst_length * (1.0 - rate)) > 1.0) {
      std::ostringstream what;
      what << "is too short for a loss rate of " << rate << " (at least " << rate / (1.0 - rate)
           << ")";
      Fail(where, "burst_length", what.str(), burst_length);
    }
  }
}

LossProcess::LossProcess(const LossSpec& spec, std::uint64_t seed) : spec_(spec), rng_(seed) {
  if (spec_.burst_length > 0.0 && spec_.rate > 0.0) {
    p_bad_to_good_ = 1.0 / spec_.burst_length;
    p_good_to_bad_ = spec_.rate / (spec_.burst_length * (1.0 - spec_.rate));
    bad_ = u_(rng_) < spec_.rate;  // start in the stationary distribution
  }
}

bool LossProcess::Drop() {
  if (spec_.rate == 0.0) return false;
  if (spec_.burst_length == 0.0) return u_(rng_) < spec_.rate;
  const bool lost = bad_;
  bad_ = bad_ ? !(u_(rng_) < p_bad_to_good_) : u_(rng_) < p_good_to_bad_;
  return lost;
}

void LinkSpec::Validate(const std::string& where) const {
  NonNegativeFinite(delay_s, where, "delay_s", 60.0);
  NonNegativeFinite(jitter_s, where, "jitter_s", 60.0);
  NonNegativeFinite(rate_hz, where, "rate_hz", 1e6);
  loss.Validate(where);
}

Link::Link(const LinkSpec& spec, std::uint64_t seed)
    : spec_(spec),
      loss_(spec.loss, Mix(seed ^ 0x4c6f7373ULL)),
      jitter_rng_(Mix(seed ^ 0x4a697474ULL)) {}

std::optional<double> Link::OfferWithExtraDelay(double t_s, double extra_delay_s) {
  ++stats_.offered;
  if (spec_.rate_hz > 0.0) {
    // Slots at the update rate; a sample earlier than the next slot is not sent.
    constexpr double kSlack = 1e-9;
    if (t_s + kSlack < next_slot_s_) {
      ++stats_.rate_limited;
      return std::nullopt;
    }
    const double period = 1.0 / spec_.rate_hz;
    next_slot_s_ = next_slot_s_ + period > t_s ? next_slot_s_ + period : t_s + period;
  }
  if (loss_.Drop()) {
    ++stats_.lost;
    return std::nullopt;
  }
  double at = t_s + spec_.delay_s + extra_delay_s;
  if (spec_.jitter_s > 0.0) at += spec_.jitter_s * u_(jitter_rng_);
  if (!spec_.reorder) at = std::max(at, last_delivery_s_);
  last_delivery_s_ = std::max(last_delivery_s_, at);
  ++stats_.delivered;
  return at;
}

double AcousticSpec::Latency(double distance_m) const {
  const double air = bit_rate_bps > 0.0 ? 8.0 * message_bytes / bit_rate_bps : 0.0;
  return distance_m / sound_speed_mps + air;
}

void AcousticSpec::Validate(const std::string& where) const {
  link.Validate(where);
  if (!(sound_speed_mps > 0.0) || !std::isfinite(sound_speed_mps)) {
    Fail(where, "sound_speed_mps", "must be positive", sound_speed_mps);
  }
  NonNegativeFinite(bit_rate_bps, where, "bit_rate_bps", 1e9);
  if (message_bytes < 1 || message_bytes > 65536) {
    Fail(where, "message_bytes", "must be in [1, 65536]", message_bytes);
  }
  if (!(range_m > 0.0) || !std::isfinite(range_m))
    Fail(where, "range_m", "must be positive", range_m);
}

std::uint64_t LinkSeed(std::uint64_t run_seed, int kind, int from, int to) {
  std::uint64_t h = Mix(run_seed);
  h = Mix(h ^ static_cast<std::uint64_t>(static_cast<std::uint32_t>(kind)));
  h = Mix(h ^ (static_cast<std::uint64_t>(static_cast<std::uint32_t>(from)) << 32 |
               static_cast<std::uint32_t>(to)));
  return h;
}

}  // namespace shoal::channel
