// SPDX-License-Identifier: Apache-2.0
#pragma once
// QoS profiles and the list of every shoal topic: the ONE place that says
// which topic uses which profile, at what rate, and why.
//
// clang-format off
// | topic (type)         | direction           | partition | profile        | rate             |
// |----------------------|---------------------|-----------|----------------|------------------|
// | shoal/Measurement    | plant -> drone i    | drone/<i> | LockstepStream | 100 Hz per drone |
// | shoal/ThrustCommand  | drone i -> plant    | drone/<i> | LockstepStream | 100 Hz per drone |
// | shoal/AcousticOut    | drone i -> plant    | drone/<i> | Command        | event, ~1 Hz     |
// | shoal/GroundTruth    | plant -> supervisor | (default) | Recording      | 100 Hz           |
// | shoal/DroneTelemetry | drone i -> superv.  | drone/<i> | Recording      | 100 Hz per drone |
// | shoal/DroneStatus    | drone i -> superv.  | drone/<i> | Status         | on change        |
// | shoal/PlantStatus    | plant -> supervisor | (default) | Status         | on change + 1 Hz |
// | shoal/RunControl     | supervisor -> all   | (default) | RunControl     | on command       |
// | shoal/ArmCommand     | superv. -> drone i  | drone/<i> | RunControl     | on decision      |
// | shoal/RecorderStatus | supervisor -> plant | (default) | Status         | every 64 steps   |
// clang-format on
// The topic "shoal/X" carries the IDL type shoal::X (C: shoal_X). 100 Hz is
// the default control rate: the per-step topics follow the configured rate.
//
// Profiles (all volatile unless stated):
// - SensorStream: best-effort, keep-last 1. The classic sensor stream: the
//   newest sample is the only one worth having. Used by nothing by default;
//   in the realtime clock a drone MAY read Measurement with it (a best-effort
//   reader matches a reliable writer; a reliable reader does NOT match a
//   best-effort writer, so writers always offer reliable).
// - LockstepStream: reliable, keep-last 8, automatic liveliness with the
//   lease (default 500 ms): the plant sees a dead drone, and a drone a dead
//   plant, within about the lease instead of after step time-outs. Lockstep needs every Measurement
//   and every ThrustCommand delivered, or the plant waits a whole timeout and
//   counts a miss. Keep-last 1 + reliable loses samples under packet loss
//   (a newer sample replaces the older before it is retransmitted), so the
//   history keeps 8. Not keep-all: a stuck or dead drone must never block the
//   plant's writer; in lockstep at most one step per drone is outstanding, so
//   8 is never reached by a live drone.
// - Command: reliable, keep-last 8. Events that must arrive (acoustic modem
//   hand-over: the loss is the channel model's job, not the transport's).
// - RunControl: reliable, transient-local, keep-last 1, automatic liveliness
//   with the lease. A process that joins late receives the current command;
//   every RunControl sample is self-contained (scenario, clock, rate
//   repeated), so keep-last 1 suffices. The lease tells the drones that the
//   supervisor is gone (its policy then applies: continue, or hold).
// - Status: reliable, transient-local, keep-last 1, automatic liveliness with
//   a lease (default 500 ms, configurable): the supervisor reads the current
//   state of each process on joining and sees a killed process within about
//   the lease (docs/dds-notes.md: 500 ms lease -> detected after about 405 ms;
//   without it, the 10 s participant lease). The reader's lease must be >=
//   the writer's to match (request-offered); use the same value on both ends.
// - Recording: reliable, transient-local, keep-last N (default 2048 samples per instance:
//   20 s at 100 Hz in realtime, about 0.3 s of a lockstep run, ample for a
//   lost packet's repair). Recorders want every sample; keep-all would give
//   back-pressure onto the plant and the drones (a slow recorder would slow
//   the control loop, and in the realtime clock break its pacing), so the
//   history is deep but bounded. The writer's history is the repair window
//   and costs memory (Cyclone holds a keep-last writer's whole history: 2048
//   telemetry samples are about 6.5 MB of a drone's 18.5 MB); 256 saved that
//   but left 1561 telemetry gaps in a loaded lockstep run across network
//   namespaces, where 2048 leaves none. Transient-local costs nothing more
//   (the history is held anyway) and hands a supervisor that attaches to a
//   run in progress the last N samples of every writer: a recorder gap
//   shorter than 20 s of a realtime run loses nothing. A lockstep run is
//   not paced by the wall clock and outruns a recorder that stalls (2048
//   steps are about 0.35 s of a 3-drone run): there the recorder says how far it
//   has written (RecorderStatus) and the plant keeps within half the
//   history of it (common/dds/recorder_window.hpp), without keep-all's
//   back-pressure from every reader.
//
// Readers and writers created without a QoS inherit their topic's QoS, so a
// Topic<T> made from TopicTraits<T> carries the profile to both ends.

#include <dds/dds.h>

#include <array>
#include <concepts>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "shoal_idl.h"

namespace shoal::dds {

/// Owning, copyable dds_qos_t with fluent setters.
class Qos {
 public:
  Qos();
  Qos(const Qos& other);
  Qos& operator=(const Qos& other);
  Qos(Qos&& other) noexcept;
  Qos& operator=(Qos&& other) noexcept;
  ~Qos();

  const dds_qos_t* get() const noexcept { return qos_; }
  dds_qos_t* get() noexcept { return qos_; }

  Qos& Reliable(dds_duration_t max_blocking_time = DDS_MSECS(100));
  Qos& BestEffort();
  Qos& KeepLast(std::int32_t depth);
  Qos& Volatile();
  Qos& TransientLocal();
  /// AUTOMATIC liveliness with the given lease.
  Qos& Liveliness(dds_duration_t lease);
  /// Partition names (publisher/subscriber QoS); wildcards '*' and '?' allowed.
  Qos& Partitions(const std::vector<std::string>& names);

 private:
  dds_qos_t* qos_;
};

/// The named QoS profiles (see the table above).
enum class Profile { kSensorStream, kLockstepStream, kCommand, kRunControl, kStatus, kRecording };

inline constexpr dds_duration_t kDefaultLivelinessLease = DDS_MSECS(500);
inline constexpr std::int32_t kLockstepDepth = 8;
inline constexpr std::int32_t kCommandDepth = 8;
inline constexpr std::int32_t kDefaultRecordingDepth = 2048;
/// History of the recorder's own Recording readers (samples per instance).
/// The writers' 2048 is the repair window; the reader's cache is what holds
/// samples the recorder has not taken yet, and a lockstep run outruns a
/// starved recorder fast (2048 steps are 0.7 s of wall time at 28x real
/// time): with 2048 on both ends, a lockstep run across network namespaces
/// next to a container build lost 1469 steps of truth and telemetry. A
/// reader's cache costs memory only while the recorder lags.
inline constexpr std::int32_t kRecorderReaderDepth = 32768;

/// Settings of the profiles that a deployment may change.
struct QosOptions {
  /// Status, LockstepStream and RunControl profiles (ns, > 0); every end of
  /// a topic must use the same lease (a reader's lease must be >= the writer's).
  dds_duration_t liveliness_lease = kDefaultLivelinessLease;
  std::int32_t recording_depth = kDefaultRecordingDepth;  ///< Recording profile (samples, > 0)
};

Qos SensorStreamQos();
Qos LockstepStreamQos(dds_duration_t liveliness_lease = kDefaultLivelinessLease);
Qos CommandQos();
Qos RunControlQos(dds_duration_t liveliness_lease = kDefaultLivelinessLease);
/// Throws std::invalid_argument when lease <= 0.
Qos StatusQos(dds_duration_t liveliness_lease = kDefaultLivelinessLease);
/// Throws std::invalid_argument when depth <= 0.
Qos RecordingQos(std::int32_t depth = kDefaultRecordingDepth);
/// The QoS of a profile; throws std::invalid_argument for invalid options.
Qos MakeQos(Profile profile, const QosOptions& options = {});

constexpr std::string_view ProfileName(Profile profile) {
  switch (profile) {
    case Profile::kSensorStream:
      return "SensorStream";
    case Profile::kLockstepStream:
      return "LockstepStream";
    case Profile::kCommand:
      return "Command";
    case Profile::kRunControl:
      return "RunControl";
    case Profile::kStatus:
      return "Status";
    case Profile::kRecording:
      return "Recording";
  }
  return "?";
}

// ---------------------------------------------------------------------------
// Every topic.

inline constexpr std::string_view kMeasurementTopic = "shoal/Measurement";
inline constexpr std::string_view kThrustCommandTopic = "shoal/ThrustCommand";
inline constexpr std::string_view kAcousticOutTopic = "shoal/AcousticOut";
inline constexpr std::string_view kGroundTruthTopic = "shoal/GroundTruth";
inline constexpr std::string_view kDroneTelemetryTopic = "shoal/DroneTelemetry";
inline constexpr std::string_view kDroneStatusTopic = "shoal/DroneStatus";
inline constexpr std::string_view kPlantStatusTopic = "shoal/PlantStatus";
inline constexpr std::string_view kRunControlTopic = "shoal/RunControl";
inline constexpr std::string_view kArmCommandTopic = "shoal/ArmCommand";
inline constexpr std::string_view kRecorderStatusTopic = "shoal/RecorderStatus";

struct TopicInfo {
  std::string_view name;       ///< DDS topic name
  std::string_view type;       ///< IDL type (module shoal)
  Profile profile;             ///< QoS profile of writers and readers
  std::string_view partition;  ///< "drone/<id>" or "" (default partition)
  std::string_view direction;  ///< writer -> readers
  std::string_view rate;       ///< nominal publication rate
  std::string_view why;        ///< reason for the profile
};

inline constexpr std::array<TopicInfo, 10> kTopics{{
    {kMeasurementTopic, "shoal::Measurement", Profile::kLockstepStream, "drone/<id>",
     "plant -> drone i", "control rate (100 Hz) per drone",
     "lockstep needs every sample; depth 8 survives retransmits, never blocks the plant"},
    {kThrustCommandTopic, "shoal::ThrustCommand", Profile::kLockstepStream, "drone/<id>",
     "drone i -> plant", "control rate (100 Hz) per drone",
     "a lost command is a lockstep miss; depth 8 survives retransmits"},
    {kAcousticOutTopic, "shoal::AcousticOut", Profile::kCommand, "drone/<id>", "drone i -> plant",
     "event (about 1 Hz) per drone", "the channel model decides loss, not the transport"},
    {kGroundTruthTopic, "shoal::GroundTruth", Profile::kRecording, "", "plant -> supervisor",
     "control rate (100 Hz)", "recorded: deep reliable history without back-pressure"},
    {kDroneTelemetryTopic, "shoal::DroneTelemetry", Profile::kRecording, "drone/<id>",
     "drone i -> supervisor", "control rate (100 Hz) per drone",
     "recorded: deep reliable history without back-pressure"},
    {kDroneStatusTopic, "shoal::DroneStatus", Profile::kStatus, "drone/<id>",
     "drone i -> supervisor", "on change",
     "current state for late joiners; liveliness lease detects a dead drone"},
    {kPlantStatusTopic, "shoal::PlantStatus", Profile::kStatus, "", "plant -> supervisor",
     "on change and 1 Hz", "current state for late joiners; liveliness lease detects a dead plant"},
    {kRunControlTopic, "shoal::RunControl", Profile::kRunControl, "", "supervisor -> all",
     "on command", "late joiners receive the current (self-contained) command"},
    {kArmCommandTopic, "shoal::ArmCommand", Profile::kRunControl, "drone/<id>",
     "supervisor -> drone i", "on decision",
     "a drone that (re)joins receives the current arm decision"},
    {kRecorderStatusTopic, "shoal::RecorderStatus", Profile::kStatus, "", "supervisor -> plant",
     "every 64 recorded steps",
     "lockstep: the plant keeps within half the recording history of the recorder"},
}};

/// The topic table as aligned text, one topic per line (for --list-topics).
std::string TopicTable();

/// Static description of a topic type: its DDS name, descriptor and profile.
/// Specialised below for every shoal type; specialise it for other types to
/// use the short constructors of Topic<T>, Sample<T> and SampleBuffer<T, N>.
template <typename T>
struct TopicTraits;

/// True for types with a TopicTraits specialisation.
template <typename T>
concept KnownTopic = requires {
  { TopicTraits<T>::kName } -> std::convertible_to<std::string_view>;
  { TopicTraits<T>::kDescriptor } -> std::convertible_to<const dds_topic_descriptor_t*>;
  { TopicTraits<T>::kProfile } -> std::convertible_to<Profile>;
};

/// The table row of a topic name; nullptr when it is not a shoal topic.
constexpr const TopicInfo* FindTopic(std::string_view name) {
  for (const TopicInfo& t : kTopics) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

// The profile comes from kTopics, so the table and the traits cannot disagree.
#define SHOAL_DDS_TOPIC_TRAITS(CType, topic_name)                               \
  template <>                                                                   \
  struct TopicTraits<CType> {                                                   \
    static constexpr std::string_view kName = topic_name;                       \
    static constexpr const dds_topic_descriptor_t* kDescriptor = &CType##_desc; \
    static constexpr Profile kProfile = FindTopic(topic_name)->profile;         \
  }

SHOAL_DDS_TOPIC_TRAITS(shoal_Measurement, kMeasurementTopic);
SHOAL_DDS_TOPIC_TRAITS(shoal_ThrustCommand, kThrustCommandTopic);
SHOAL_DDS_TOPIC_TRAITS(shoal_AcousticOut, kAcousticOutTopic);
SHOAL_DDS_TOPIC_TRAITS(shoal_GroundTruth, kGroundTruthTopic);
SHOAL_DDS_TOPIC_TRAITS(shoal_DroneTelemetry, kDroneTelemetryTopic);
SHOAL_DDS_TOPIC_TRAITS(shoal_DroneStatus, kDroneStatusTopic);
SHOAL_DDS_TOPIC_TRAITS(shoal_PlantStatus, kPlantStatusTopic);
SHOAL_DDS_TOPIC_TRAITS(shoal_RunControl, kRunControlTopic);
SHOAL_DDS_TOPIC_TRAITS(shoal_ArmCommand, kArmCommandTopic);
SHOAL_DDS_TOPIC_TRAITS(shoal_RecorderStatus, kRecorderStatusTopic);

#undef SHOAL_DDS_TOPIC_TRAITS

}  // namespace shoal::dds
