// SPDX-License-Identifier: Apache-2.0
#include "sim/loop_timing.hpp"

#include <algorithm>

namespace shoal {
namespace {

double Max(const std::vector<double>& values, std::size_t from) {
  return from >= values.size()
             ? 0.0
             : *std::max_element(values.begin() + static_cast<long>(from), values.end());
}

/// The q-quantile of values[from, end): through `scratch` unless in place.
double Quantile(std::vector<double>& values, std::size_t from, double q, bool in_place,
                std::vector<double>& scratch) {
  if (from >= values.size()) return 0.0;
  if (in_place && from == 0) return QuantileInPlace(values, q);
  scratch.assign(values.begin() + static_cast<long>(from), values.end());
  return QuantileInPlace(scratch, q);
}

}  // namespace

double QuantileInPlace(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::min<double>(
      static_cast<double>(v.size() - 1), q * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

void LoopTiming::Reserve(std::size_t latencies, std::size_t starts, std::size_t period_samples) {
  latencies_us_.clear();
  latencies_us_.reserve(latencies);
  start_lateness_us_.clear();
  start_lateness_us_.reserve(starts);
  scratch_.clear();
  scratch_.reserve(period_samples);
  latency_from_ = lateness_from_ = 0;
}

LoopTiming::Figures LoopTiming::Period() {
  const Figures f = Of(latency_from_, lateness_from_, false);
  latency_from_ = latencies_us_.size();
  lateness_from_ = start_lateness_us_.size();
  return f;
}

LoopTiming::Figures LoopTiming::Whole() { return Of(0, 0, true); }

LoopTiming::Figures LoopTiming::Of(std::size_t latency_from, std::size_t lateness_from,
                                   bool in_place) {
  Figures f;
  f.latency_p50_us = Quantile(latencies_us_, latency_from, 0.50, in_place, scratch_);
  f.latency_p99_us = Quantile(latencies_us_, latency_from, 0.99, in_place, scratch_);
  f.latency_max_us = Max(latencies_us_, latency_from);
  f.start_lateness_p99_us = Quantile(start_lateness_us_, lateness_from, 0.99, in_place, scratch_);
  f.start_lateness_max_us = Max(start_lateness_us_, lateness_from);
  return f;
}

}  // namespace shoal
