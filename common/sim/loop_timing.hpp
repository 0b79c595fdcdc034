// SPDX-License-Identifier: Apache-2.0
#pragma once
// The plant's figures of a realtime loop: the latency of each command (from
// the measurement's publication to its command's arrival, wall clock) and
// how late each step started against its schedule. PlantStatus carries them
// about once a second while running — for the last status period only, since
// a quantile of the whole run so far would cost O(run) every second inside the
// loop — and for the whole run in its final status.
//
// No allocation while running once Reserve has been called with the run's
// size: the samples are kept in buffers reserved for the whole run, and a
// period's quantiles go through a scratch buffer reserved for two periods.

#include <cstddef>
#include <vector>

namespace shoal {

class LoopTiming {
 public:
  struct Figures {
    double latency_p50_us = 0.0, latency_p99_us = 0.0, latency_max_us = 0.0;
    double start_lateness_p99_us = 0.0, start_lateness_max_us = 0.0;
  };

  /// Clears the figures and reserves room for `latencies` command latencies,
  /// `starts` step starts and `period_samples` samples of one status period.
  void Reserve(std::size_t latencies, std::size_t starts, std::size_t period_samples);

  void AddLatency(double us) { latencies_us_.push_back(us); }
  void AddStartLateness(double us) { start_lateness_us_.push_back(us); }
  /// Commands timed so far in the run.
  std::size_t latency_samples() const { return latencies_us_.size(); }

  /// The figures since the last call of Period (or Reserve); 0 when no
  /// sample came in that time.
  Figures Period();
  /// The figures of the whole run (reorders the samples: at the run's end).
  Figures Whole();

 private:
  Figures Of(std::size_t latency_from, std::size_t lateness_from, bool in_place);

  std::vector<double> latencies_us_;
  std::vector<double> start_lateness_us_;
  std::vector<double> scratch_;
  std::size_t latency_from_ = 0, lateness_from_ = 0;
};

/// The q-quantile (0..1) of v, nearest rank (reorders v); 0 when v is empty.
double QuantileInPlace(std::vector<double>& v, double q);

}  // namespace shoal
