// SPDX-License-Identifier: Apache-2.0
#pragma once
// Models of the links between the world and a drone's sensors, and between
// drones (docs/architecture.md, "Rates"): what arrives, when, and what never does.
//
// A Link takes the samples a sensor produces and decides, for each, whether
// it is delivered and when: an update rate (samples faster than it are not
// sent), a loss process (Bernoulli, or Gilbert-Elliott bursts), a fixed delay
// and a bounded random jitter. Deliveries keep their order unless reordering
// is allowed. Everything is seeded: a run is reproducible from its seed.
// Zero loss, zero delay, zero jitter and no rate limit are exactly
// transparent (every sample, delivered at the time it was produced).

#include <cstdint>
#include <optional>
#include <random>
#include <string>

namespace shoal::channel {

/// Loss of a link. With burst_length 0 the losses are independent
/// (Bernoulli with probability `rate`). Otherwise a two-state Markov chain
/// (Gilbert-Elliott: every sample is lost in the bad state, none in the good
/// one) whose stationary loss rate is `rate` and whose mean run of
/// consecutive losses is `burst_length` samples:
///   P(bad -> good) = 1 / burst_length,
///   P(good -> bad) = rate / (burst_length (1 - rate)).
/// Independent losses have mean burst 1 / (1 - rate), so burst_length must be
/// at least rate / (1 - rate) (P(good -> bad) <= 1) and at least 1.
struct LossSpec {
  double rate = 0.0;          ///< mean fraction of samples lost, [0, 1)
  double burst_length = 0.0;  ///< mean loss burst (samples); 0: independent losses

  bool lossless() const { return rate == 0.0; }
  /// Throws std::invalid_argument naming `where` and the field.
  void Validate(const std::string& where) const;
};

class LossProcess {
 public:
  LossProcess(const LossSpec& spec, std::uint64_t seed);
  /// Whether the next sample is lost (advances the chain by one sample).
  bool Drop();

 private:
  LossSpec spec_;
  double p_good_to_bad_ = 0.0, p_bad_to_good_ = 1.0;
  bool bad_ = false;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
};

/// A sensor or message link.
struct LinkSpec {
  double delay_s = 0.0;   ///< fixed latency (s), >= 0
  double jitter_s = 0.0;  ///< extra latency, uniform in [0, jitter_s] (s), >= 0
  bool reorder = false;   ///< let a later sample overtake an earlier one (jitter only)
  double rate_hz = 0.0;   ///< at most this many samples per second pass; 0: no limit
  LossSpec loss;

  bool transparent() const {
    return delay_s == 0.0 && jitter_s == 0.0 && rate_hz == 0.0 && loss.lossless();
  }
  void Validate(const std::string& where) const;  ///< throws std::invalid_argument
};

struct LinkStats {
  std::uint64_t offered = 0, rate_limited = 0, lost = 0, delivered = 0;
};

class Link {
 public:
  Link(const LinkSpec& spec, std::uint64_t seed);

  /// A sample produced at t_s (non-decreasing between calls): its delivery
  /// time (>= t_s), or nothing when it is rate-limited or lost.
  std::optional<double> Offer(double t_s) { return OfferWithExtraDelay(t_s, 0.0); }
  /// Same, with a sample-specific latency added (e.g. acoustic propagation).
  std::optional<double> OfferWithExtraDelay(double t_s, double extra_delay_s);

  const LinkStats& stats() const { return stats_; }
  const LinkSpec& spec() const { return spec_; }

 private:
  LinkSpec spec_;
  LossProcess loss_;
  std::mt19937_64 jitter_rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  double next_slot_s_ = -1e300;
  double last_delivery_s_ = -1e300;
  LinkStats stats_;
};

/// The acoustic channel between two drones: a link (loss, jitter) plus the
/// physics of an underwater modem: propagation at the speed of sound, the
/// packet's air time from its size and the bit rate, and a maximum range.
struct AcousticSpec {
  LinkSpec link;  ///< loss and jitter (its delay_s adds to the physics)
  double sound_speed_mps = 1500.0;
  double bit_rate_bps = 0.0;  ///< 0: packet air time neglected
  int message_bytes = 32;
  double range_m = 1000.0;  ///< farther receivers get nothing

  /// Latency of one message over `distance_m`: propagation plus air time.
  double Latency(double distance_m) const;
  void Validate(const std::string& where) const;  ///< throws std::invalid_argument
};

/// A seed for one link, derived from the run's seed and the link's identity
/// (kind, from, to), so adding a link or a noise draw elsewhere does not
/// change another link's realisation.
std::uint64_t LinkSeed(std::uint64_t run_seed, int kind, int from, int to);

}  // namespace shoal::channel
