// SPDX-License-Identifier: Apache-2.0
#include "dds/raw_tap.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <optional>
#include <span>
#include <vector>

#include "dds/cdr_peek.hpp"
#include "dds/error.hpp"
#include "dds/partitions.hpp"
#include "shoal_idl.h"

namespace shoal::dds {
namespace {

template <typename T>
constexpr TapTopic TopicOf(bool per_drone, std::ptrdiff_t stamp, std::ptrdiff_t drone,
                           bool decode = true) {
  return TapTopic{FindTopic(TopicTraits<T>::kName),
                  TopicTraits<T>::kDescriptor,
                  per_drone,
                  stamp,
                  drone,
                  offsetof(T, run_id),
                  decode};
}

// Every type has stamp_ns but RecorderStatus; every per-drone type has drone_id.
#define SHOAL_TAP_DRONE(T) TopicOf<T>(true, offsetof(T, stamp_ns), offsetof(T, drone_id))
#define SHOAL_TAP_GLOBAL(T) TopicOf<T>(false, offsetof(T, stamp_ns), -1)
// The per-step @final types whose head is read from the bytes (cdr_peek.hpp).
#define SHOAL_TAP_HEAD(T) TopicOf<T>(true, offsetof(T, stamp_ns), offsetof(T, drone_id), false)

const std::array<TapTopic, 10> kTapTopics{{
    SHOAL_TAP_HEAD(shoal_Measurement),
    SHOAL_TAP_HEAD(shoal_ThrustCommand),
    SHOAL_TAP_HEAD(shoal_AcousticOut),
    SHOAL_TAP_GLOBAL(shoal_GroundTruth),
    SHOAL_TAP_DRONE(shoal_DroneTelemetry),
    SHOAL_TAP_DRONE(shoal_DroneStatus),
    SHOAL_TAP_GLOBAL(shoal_PlantStatus),
    SHOAL_TAP_GLOBAL(shoal_RunControl),
    SHOAL_TAP_DRONE(shoal_ArmCommand),
    TopicOf<shoal_RecorderStatus>(false, -1, -1),
}};

#undef SHOAL_TAP_DRONE
#undef SHOAL_TAP_GLOBAL
#undef SHOAL_TAP_HEAD

// The head PeekDroneHead reads: drone_id, run_id, step, stamp_ns, in order.
template <typename T>
constexpr bool HeadLayout() {
  return offsetof(T, drone_id) == 0 && offsetof(T, run_id) == 8 && offsetof(T, step) == 16 &&
         offsetof(T, stamp_ns) == 24;
}
static_assert(HeadLayout<shoal_Measurement>() && HeadLayout<shoal_ThrustCommand>() &&
                  HeadLayout<shoal_AcousticOut>(),
              "the peeked types must begin with drone_id, run_id, step, stamp_ns");

// The tables agree: the tap covers every topic of kTopics, in its order.
constexpr bool SameOrder() {
  for (std::size_t i = 0; i < kTopics.size(); ++i) {
    if (kTopics[i].name !=
        std::array<std::string_view, 10>{kMeasurementTopic, kThrustCommandTopic, kAcousticOutTopic,
                                         kGroundTruthTopic, kDroneTelemetryTopic, kDroneStatusTopic,
                                         kPlantStatusTopic, kRunControlTopic, kArmCommandTopic,
                                         kRecorderStatusTopic}[i]) {
      return false;
    }
  }
  return true;
}
static_assert(SameOrder(), "RawTap's table must follow kTopics");

Qos TapReaderQos(const TapTopic& t, const QosOptions& options, RawTap::Delivery delivery) {
  Qos q = MakeQos(t.info->profile, options);
  // Deep enough for a recorder that falls behind by the plant's window; the
  // durability and liveliness of the profile stay (they must match).
  q.KeepLast(options.recording_depth);
  // Best effort for the per-step streams only: the status and run-control
  // topics keep their reliability (keep-last 1: a stuck reader holds no
  // writer up), and so their instance notices (a drone gone).
  const bool stream = t.info->profile == Profile::kLockstepStream ||
                      t.info->profile == Profile::kRecording ||
                      t.info->profile == Profile::kSensorStream;
  if (delivery == RawTap::Delivery::kBestEffort && stream) q.BestEffort();
  dds_qset_userdata(q.get(), kObserverUserData.data(), kObserverUserData.size());
  return q;
}

// The drone id of a key-only notice's serialized key. Every keyed shoal
// type has the key drone_id alone, its first field: the 4-byte
// encapsulation header (odd second byte: little endian), in XCDR2 of an
// appendable type a DHEADER (4), then the int32.
std::optional<std::int32_t> KeyDroneId(std::span<const std::byte> key) {
  if (key.size() != 8 && key.size() != 12) return std::nullopt;
  const bool little = (static_cast<unsigned>(key[1]) & 1) != 0;
  const std::size_t at = key.size() == 12 ? 8 : 4;
  std::uint32_t u = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto b = static_cast<std::uint32_t>(key[at + i]);
    u |= little ? b << (8 * i) : b << (8 * (3 - i));
  }
  return static_cast<std::int32_t>(u);
}

bool IsObserver(const dds_builtintopic_endpoint_t& e) {
  void* data = nullptr;
  std::size_t size = 0;
  if (e.qos == nullptr || !dds_qget_userdata(e.qos, &data, &size)) return false;
  const bool observer =
      size == kObserverUserData.size() && std::memcmp(data, kObserverUserData.data(), size) == 0;
  dds_free(data);
  return observer;
}

}  // namespace

std::span<const TapTopic> TapTopics() noexcept { return kTapTopics; }

std::int32_t CountActiveReaders(dds_entity_t writer) noexcept {
  std::array<dds_instance_handle_t, 256> handles{};
  const dds_return_t n = dds_get_matched_subscriptions(writer, handles.data(), handles.size());
  if (n < 0) return n;
  std::int32_t active = 0;
  for (dds_return_t i = 0; i < std::min<dds_return_t>(n, handles.size()); ++i) {
    dds_builtintopic_endpoint_t* e = dds_get_matched_subscription_data(writer, handles[i]);
    if (e == nullptr) continue;  // unmatched since
    if (!IsObserver(*e)) ++active;
    dds_builtintopic_free_endpoint(e);
  }
  return active;
}

struct RawTap::Channel {
  const TapTopic* topic;
  Entity reader;
  Entity condition;
  // One C sample of the topic's type, zeroed. (Of 8-byte words: a zeroed
  // std::max_align_t leaves its long double's padding bytes undefined.)
  std::vector<std::uint64_t> storage;

  void* sample() { return storage.data(); }
};

RawTap::RawTap(const Participant& participant, const QosOptions& options, Delivery delivery)
    : default_sub_(dds_create_subscriber(participant.handle(), nullptr, nullptr),
                   "dds_create_subscriber(tap)"),
      drones_sub_(Subscriber(participant, {kAllDronesPartition}).release()) {
  for (const TapTopic& t : kTapTopics) {
    // The participant's own topic when it has one (a second create with
    // other settings would be refused), else the profile's.
    const std::string name(t.info->name);
    const dds_entity_t own =
        dds_find_topic(DDS_FIND_SCOPE_PARTICIPANT, participant.handle(), name.c_str(), nullptr, 0);
    if (own > 0) {
      topics_.emplace_back(own);
    } else {
      const Qos topic_qos = MakeQos(t.info->profile, options);
      topics_.emplace_back(dds_create_topic(participant.handle(), t.descriptor, name.c_str(),
                                            topic_qos.get(), nullptr),
                           "dds_create_topic(" + name + ")");
    }
    const Qos reader_qos = TapReaderQos(t, options, delivery);
    auto c = std::make_unique<Channel>();
    c->topic = &t;
    c->reader = Entity(dds_create_reader(t.per_drone ? drones_sub_.handle() : default_sub_.handle(),
                                         topics_.back().handle(), reader_qos.get(), nullptr),
                       "dds_create_reader(tap " + name + ")");
    c->condition = Entity(dds_create_readcondition(c->reader.handle(), kNotReadMask),
                          "dds_create_readcondition");
    const std::size_t words =
        (t.descriptor->m_size + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);
    c->storage.assign(words, 0);
    channels_.push_back(std::move(c));
  }
}

RawTap::~RawTap() {
  for (auto& c : channels_) {
    c->condition.reset();
    c->reader.reset();
    dds_sample_free(c->sample(), c->topic->descriptor, DDS_FREE_CONTENTS);
  }
}

void RawTap::Attach(WaitSet& waitset, dds_attach_t token) {
  for (auto& c : channels_) {
    const dds_return_t rc = dds_waitset_attach(waitset.handle(), c->condition.handle(), token);
    if (rc < 0) throw Error(rc, "dds_waitset_attach(tap)");
  }
}

// Takes one sample of `c`: returns 1 when one was taken (whether or not it
// carried data), 0 when the reader is empty, or a negative code.
//
// The bytes come from reading the sample's serialized form (readcdr), the
// decoded sample from then taking the same sample typed, as every reader of
// shoal takes: the one sample in the READ state is the one just read.
std::int32_t RawTap::TakeOne(Channel& c, const Visitor& visit, std::int32_t& visited) {
  constexpr std::uint32_t kAny = DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE;
  ddsi_serdata* sd = nullptr;
  dds_sample_info_t info{};
  const dds_return_t n =
      dds_readcdr(c.reader.handle(), &sd, 1, &info, DDS_NOT_READ_SAMPLE_STATE | kAny);
  if (n <= 0) return n;
  const std::uint32_t size = ddsi_serdata_size(sd);
  bytes_.resize(size);
  ddsi_serdata_to_ser(sd, 0, size, bytes_.data());
  ddsi_serdata_unref(sd);
  // Removes the read sample, into the typed storage when it is to be decoded.
  void* typed = c.sample();
  dds_sample_info_t taken{};
  const bool decode = info.valid_data && c.topic->decode;
  dds_return_t t = 0;
  if (decode) {
    t = dds_take_mask(c.reader.handle(), &typed, &taken, 1, 1, DDS_READ_SAMPLE_STATE | kAny);
  } else {
    ddsi_serdata* gone = nullptr;
    t = dds_takecdr(c.reader.handle(), &gone, 1, &taken, DDS_READ_SAMPLE_STATE | kAny);
    if (t > 0) ddsi_serdata_unref(gone);
  }
  if (t < 0) return t;
  if (!info.valid_data) {
    if (c.topic->drone_offset < 0) return 1;
    if (const auto id = KeyDroneId(bytes_)) {
      TapSample s{c.topic, *id, 0, 0, {}, nullptr, info.source_timestamp};
      s.valid = false;
      s.instance_state = info.instance_state;
      visit(s);
      ++visited;
    }
    return 1;
  }
  TapSample s{c.topic, -1, 0, 0, bytes_, nullptr, info.source_timestamp};
  if (!decode) {
    // Only the head is wanted of these: read from the bytes (cdr_peek.hpp).
    const auto h = PeekDroneHead(bytes_);
    if (!h) {
      ++undecodable_;
      return 1;
    }
    s.drone_id = h->drone_id, s.run_id = h->run_id, s.stamp_ns = h->stamp_ns;
  } else {
    if (t != 1 || !taken.valid_data || taken.source_timestamp != info.source_timestamp) {
      ++undecodable_;  // not the sample read: never expected
      return 1;
    }
    const auto* base = static_cast<const unsigned char*>(c.sample());
    s.typed = c.sample();
    if (c.topic->drone_offset >= 0) std::memcpy(&s.drone_id, base + c.topic->drone_offset, 4);
    if (c.topic->stamp_offset >= 0) std::memcpy(&s.stamp_ns, base + c.topic->stamp_offset, 8);
    std::memcpy(&s.run_id, base + c.topic->run_offset, 8);
  }
  visit(s);
  ++visited;
  return 1;
}

std::int32_t RawTap::TakeAll(const Visitor& visit) {
  std::int32_t visited = 0;
  for (auto& c : channels_) {
    for (;;) {
      const std::int32_t r = TakeOne(*c, visit, visited);
      if (r < 0) return r;
      if (r == 0) break;
    }
  }
  return visited;
}

}  // namespace shoal::dds
