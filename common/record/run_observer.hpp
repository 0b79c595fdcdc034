// SPDX-License-Identifier: Apache-2.0
#pragma once
// RunObserver: watches a run from the outside, on its own thread.
//
// It takes every sample of every topic through a RawTap (dds/raw_tap.hpp),
// hands each one over as wire CDR, and feeds the view model
// (view/view_model.hpp) so the sink also gets the view's JSON messages. Two
// sinks use it: the supervisor's run.mcap (mcap_sink.hpp) and shoal-view's
// WebSocket server. The observer only reads: a run with one attached is the
// same run.
//
// Which run: a fixed one (the supervisor's), or the latest the supervisor
// announced on RunControl (a viewer that follows runs as they come; it loads
// the scenario named in the command).

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "dds/participant.hpp"
#include "dds/qos.hpp"
#include "dds/raw_tap.hpp"
#include "dds/waitset.hpp"
#include "scenario/scenario.hpp"
#include "view/view_model.hpp"

namespace shoal::record {

/// "/shoal/GroundTruth", "/shoal/drone/3/Measurement": the channel of a
/// topic (and drone) in run.mcap and on the WebSocket.
std::string ChannelTopic(const dds::TapTopic& topic, std::int32_t drone_id);

/// What the observer hands over; called on the observer's thread only.
class ObserverSink {
 public:
  virtual ~ObserverSink() = default;
  /// A run begins (the scenario is loaded): before any of its samples.
  virtual void OnRun(std::uint64_t run_id, const Scenario& scenario,
                     const view::ViewModel& model) = 0;
  /// A sample of the run (or of no run yet: run id 0), `log_time_ns` on the
  /// run clock.
  virtual void OnSample(const dds::TapSample& s, std::uint64_t log_time_ns) = 0;
  virtual void OnView(const view::ViewMessage& m) = 0;
};

struct ObserverOptions {
  dds::RawTap::Delivery delivery = dds::RawTap::Delivery::kReliable;
  /// The run to observe, with its scenario; none: follow RunControl.
  std::optional<std::uint64_t> run_id;
  const Scenario* scenario = nullptr;  ///< with run_id; outlives the observer
  int every_steps = 10;                ///< view frames every that many steps
};

class RunObserver {
 public:
  /// Creates the tap (throws dds::Error); the thread starts with Start().
  RunObserver(const dds::Participant& participant, const dds::QosOptions& qos,
              ObserverOptions options, ObserverSink& sink);
  ~RunObserver();
  RunObserver(const RunObserver&) = delete;
  RunObserver& operator=(const RunObserver&) = delete;

  void Start();
  /// Takes what is still in the readers, then stops the thread. Idempotent.
  void Stop();

  std::uint64_t samples() const noexcept { return samples_; }
  std::uint64_t undecodable() const noexcept;
  /// Samples of another run, not handed over.
  std::uint64_t other_runs() const noexcept { return other_runs_; }
  /// Why following a run failed (its scenario did not load), "" if it did not.
  std::string problem() const;

 private:
  void Loop();
  void Visit(const dds::TapSample& s);
  void OnRunControl(const dds::TapSample& s);
  void FeedView(const dds::TapSample& s);

  ObserverOptions opt_;
  ObserverSink& sink_;
  dds::RawTap tap_;
  dds::WaitSet waitset_;
  std::thread thread_;
  std::atomic<bool> stop_{false};

  std::uint64_t run_id_ = 0;            // the run followed (0: none yet)
  std::optional<Scenario> loaded_;      // its scenario, when following RunControl
  const Scenario* scenario_ = nullptr;  // the run's scenario (opt_.scenario or loaded_)
  std::unique_ptr<view::ViewModel> model_;
  std::int64_t clock_ns_ = 0;  // latest run time seen
  std::atomic<std::uint64_t> samples_{0}, other_runs_{0};
  mutable std::mutex problem_mutex_;
  std::string problem_;
  view::ViewModel::Sink view_sink_;
};

}  // namespace shoal::record
