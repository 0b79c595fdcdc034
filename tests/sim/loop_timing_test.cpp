// SPDX-License-Identifier: Apache-2.0
// The plant's loop figures (sim/loop_timing.hpp): nearest-rank quantiles,
// per status period and over the whole run.
#include "sim/loop_timing.hpp"

#include <catch2/catch.hpp>
#include <vector>

using namespace shoal;

TEST_CASE("loop timing: nearest-rank quantiles", "[loop_timing]") {
  std::vector<double> v;
  CHECK(QuantileInPlace(v, 0.5) == 0.0);  // nothing timed
  v = {5.0, 1.0, 4.0, 2.0, 3.0};
  CHECK(QuantileInPlace(v, 0.0) == 1.0);
  CHECK(QuantileInPlace(v, 0.5) == 3.0);
  CHECK(QuantileInPlace(v, 0.99) == 5.0);
  CHECK(QuantileInPlace(v, 1.0) == 5.0);
  // 101 values 0..100: the p-quantile is 100 p.
  std::vector<double> w;
  for (int i = 100; i >= 0; --i) w.push_back(i);
  CHECK(QuantileInPlace(w, 0.99) == 99.0);
  CHECK(QuantileInPlace(w, 0.5) == 50.0);
}

TEST_CASE("loop timing: a period's figures cover only its own samples, the run's all of them",
          "[loop_timing]") {
  LoopTiming t;
  t.Reserve(1000, 100, 64);
  const LoopTiming::Figures none = t.Period();
  CHECK(none.latency_p50_us == 0.0);
  CHECK(none.start_lateness_max_us == 0.0);

  for (int i = 1; i <= 9; ++i) t.AddLatency(10.0 * i);  // 10 .. 90
  t.AddStartLateness(3.0);
  t.AddStartLateness(7.0);
  const LoopTiming::Figures first = t.Period();
  CHECK(first.latency_p50_us == 50.0);
  CHECK(first.latency_max_us == 90.0);
  CHECK(first.start_lateness_max_us == 7.0);

  t.AddLatency(1000.0);  // a second period: one slow command
  const LoopTiming::Figures second = t.Period();
  CHECK(second.latency_p50_us == 1000.0);
  CHECK(second.latency_max_us == 1000.0);
  CHECK(second.start_lateness_max_us == 0.0);  // no step started in it

  const LoopTiming::Figures run = t.Whole();
  CHECK(t.latency_samples() == 10);
  CHECK(run.latency_p50_us == 60.0);  // 10 values: rank round(0.5 * 9) = 5 -> 60
  CHECK(run.latency_max_us == 1000.0);
  CHECK(run.start_lateness_p99_us == 7.0);

  t.Reserve(10, 10, 4);  // a new run starts empty
  CHECK(t.latency_samples() == 0);
  CHECK(t.Whole().latency_max_us == 0.0);
}
