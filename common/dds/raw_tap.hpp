// SPDX-License-Identifier: Apache-2.0
#pragma once
// RawTap: a read-only observer of every shoal topic, taking each sample as
// the CDR bytes that came off the wire (for recording and live viewing).
//
// One reader per topic: default-partition topics in "", drone topics through
// one Subscriber in "drone/*". Each sample is handed over as its serialized
// form (the 4-byte encapsulation header and the payload, exactly as Cyclone
// received it) together with the sample decoded into its C type, so the
// caller can read its drone id and stamp without parsing CDR.
//
// Observers must not count as a drone: every tap reader carries the user data
// kObserverUserData, and the plant's start-up gate (CountActiveReaders) skips
// readers that carry it.

#include <dds/dds.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "dds/entity.hpp"
#include "dds/participant.hpp"
#include "dds/qos.hpp"
#include "dds/waitset.hpp"

namespace shoal::dds {

/// User data on every observer reader ("not a participant of the run").
inline constexpr std::string_view kObserverUserData = "shoal-observer";

/// Readers matched to `writer` that are not observers (their user data is not
/// kObserverUserData), or a negative code.
std::int32_t CountActiveReaders(dds_entity_t writer) noexcept;

/// The C sample type of one topic, and where its common fields are.
struct TapTopic {
  const TopicInfo* info;  ///< row of kTopics
  const dds_topic_descriptor_t* descriptor;
  bool per_drone;               ///< lives in "drone/<id>"
  std::ptrdiff_t stamp_offset;  ///< offsetof(T, stamp_ns), or -1 when T has none
  std::ptrdiff_t drone_offset;  ///< offsetof(T, drone_id), or -1 when T has none
  std::ptrdiff_t run_offset;    ///< offsetof(T, run_id) (every shoal type has one)
  /// Whether samples are decoded (TapSample::typed); the per-step @final
  /// types that only get recorded have their head read from the bytes.
  bool decode = true;
};

/// Every shoal topic, in the order of kTopics.
std::span<const TapTopic> TapTopics() noexcept;

/// One sample as received.
struct TapSample {
  const TapTopic* topic;
  std::int32_t drone_id;           ///< the sample's drone_id; -1 for topics without one
  std::int64_t stamp_ns;           ///< the sample's stamp_ns (run clock); 0 when it has none
  std::uint64_t run_id;            ///< the sample's run_id
  std::span<const std::byte> cdr;  ///< encapsulation header + payload, valid during the call
  const void* typed;  ///< the sample decoded as *topic->descriptor's C type (null for a notice)
  dds_time_t source_timestamp;  ///< writer's clock (ns since the epoch)
  /// False for a key-only notice (cdr empty; only drone_id is set): the
  /// instance was disposed or its last writer is gone (instance_state).
  bool valid = true;
  dds_instance_state_t instance_state = DDS_IST_ALIVE;
};

class RawTap {
 public:
  /// How the tap's readers ask for data.
  enum class Delivery {
    kReliable,    ///< recording: reliable, the Recording profile's depth for every topic
    kBestEffort,  ///< live viewing: the per-step streams best effort (a stuck observer holds no
                  ///< writer up)
  };
  /// Creates the topics (with the profile settings of `options`, like every
  /// other process), the subscribers and one reader per topic. Throws Error.
  RawTap(const Participant& participant, const QosOptions& options, Delivery delivery);
  ~RawTap();
  RawTap(const RawTap&) = delete;
  RawTap& operator=(const RawTap&) = delete;

  /// Attaches one read condition per reader to `waitset`, with `token`.
  void Attach(WaitSet& waitset, dds_attach_t token);

  /// Takes every available sample of every topic, oldest first per topic,
  /// calling `visit` for each one with data, and for the key-only notices
  /// of per-drone topics (a drone's writer gone). Returns how many were
  /// visited, or a negative code (the first failing take).
  using Visitor = std::function<void(const TapSample&)>;
  std::int32_t TakeAll(const Visitor& visit);

  /// Samples Cyclone refused to deserialise (a malformed sample from a
  /// foreign writer): skipped and counted.
  std::uint64_t undecodable() const noexcept { return undecodable_; }

 private:
  struct Channel;
  std::int32_t TakeOne(Channel& c, const Visitor& visit, std::int32_t& visited);

  std::vector<Entity> topics_;
  Entity default_sub_, drones_sub_;
  std::vector<std::unique_ptr<Channel>> channels_;
  std::vector<std::byte> bytes_;  // the current sample's CDR
  std::uint64_t undecodable_ = 0;
};

}  // namespace shoal::dds
