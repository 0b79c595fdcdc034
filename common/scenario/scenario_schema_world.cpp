// SPDX-License-Identifier: Apache-2.0
// The scenario schema, continued: the world's sections (obstacles, passages,
// disturbance, sensors, channel). See scenario_schema.cpp.

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "scenario/scenario_schema.hpp"

namespace shoal {

using schema::Closed;
using schema::Interval;
using schema::MaxNorm;
using schema::NonNegative;
using schema::Positive;
using schema::Range;
using schema::Section;

namespace {

const Section<CameraSpec>& Camera() {
  using F = schema::Fields<CameraSpec>;
  static const Section<CameraSpec> table(
      "The camera that observes the neighbours (its rate is `rates.camera_hz`).",
      {F::Number("range_m", &CameraSpec::range_m, Positive(), "m",
                 "neighbours farther than this are not seen"),
       F::Number("fov_deg", &CameraSpec::fov_deg, Interval(0.0, 360.0, true, false), "deg",
                 "full horizontal field of view, centred on the bow"),
       F::Number("noise_pos_m", &CameraSpec::noise_pos_m, NonNegative(), "m",
                 "std. dev. of the relative position, per axis"),
       F::Number("noise_psi_rad", &CameraSpec::noise_psi_rad, NonNegative(), "rad",
                 "std. dev. of the relative heading"),
       F::Number("noise_vel_mps", &CameraSpec::noise_vel_mps, NonNegative(), "m/s",
                 "std. dev. of the relative velocity, per axis")});
  return table;
}

/// The keys every link has, for a T whose link `link` returns.
template <typename T, typename Link>
std::vector<schema::Entry<T>> LinkEntries(Link link) {
  using F = schema::Fields<T>;
  return {
      F::Number(
          "loss", [link](auto& t) -> auto& { return std::invoke(link, t).loss.rate; },
          Interval(0.0, 1.0, false, true), "", "the mean fraction of samples lost"),
      F::Number(
          "burst_length",
          [link](auto& t) -> auto& { return std::invoke(link, t).loss.burst_length; },
          NonNegative(), "samples",
          "0: independent losses; else the mean burst (Gilbert–Elliott), at least 1 and at least "
          "loss / (1 − loss)"),
      F::Number(
          "delay_s", [link](auto& t) -> auto& { return std::invoke(link, t).delay_s; },
          Closed(0.0, 60.0), "s", "fixed latency"),
      F::Number(
          "jitter_s", [link](auto& t) -> auto& { return std::invoke(link, t).jitter_s; },
          Closed(0.0, 60.0), "s", "extra latency, uniform in [0, jitter_s]"),
      F::Flag(
          "reorder", [link](auto& t) -> auto& { return std::invoke(link, t).reorder; },
          "let a later sample overtake an earlier one")};
}

const Section<channel::LinkSpec>& CameraLink() {
  static const Section<channel::LinkSpec> table(
      "Neighbour observations, per observer and neighbour (the rate is `rates.camera_hz`).",
      LinkEntries<channel::LinkSpec>(schema::kSelf));
  return table;
}

const Section<channel::LinkSpec>& OwnStateLink() {
  using F = schema::Fields<channel::LinkSpec>;
  static const Section<channel::LinkSpec> table(
      "The drone's own-state sensors (compass, DVL/IMU), per drone.", [] {
        auto entries = LinkEntries<channel::LinkSpec>(schema::kSelf);
        entries.push_back(F::Number("rate_hz", &channel::LinkSpec::rate_hz, Closed(0.0, 1e6), "Hz",
                                    "at most this many samples per second; 0: no limit"));
        return entries;
      }());
  return table;
}

const Section<channel::AcousticSpec>& AcousticLink() {
  using F = schema::Fields<channel::AcousticSpec>;
  using A = channel::AcousticSpec;
  static const Section<channel::AcousticSpec> table(
      "Acoustic messages between drones, per sender and receiver: the link plus an underwater "
      "modem's physics; they always take their propagation time.",
      [] {
        auto entries = LinkEntries<A>(&A::link);
        entries.push_back(F::Number("sound_speed_mps", &A::sound_speed_mps, Positive(), "m/s",
                                    "propagation speed"));
        entries.push_back(F::Number("bit_rate_bps", &A::bit_rate_bps, Closed(0.0, 1e9), "bit/s",
                                    "the packet's air time from its size; 0: neglected"));
        entries.push_back(F::Integer("message_bytes", &A::message_bytes, Closed(1, 65536), "bytes",
                                     "size of one message"));
        entries.push_back(
            F::Number("range_m", &A::range_m, Positive(), "m", "farther receivers get nothing"));
        return entries;
      }());
  return table;
}

}  // namespace

const Section<ObstacleSpec>& ObstaclesSchema() {
  using F = schema::Fields<ObstacleSpec>;
  static const Section<ObstacleSpec> table(
      "One circular obstacle each; a moving one drifts at a constant velocity.",
      {F::Vector<2>("center", &ObstacleSpec::center, "[x, y]", Range(), "m", "centre at t = 0, NED")
           .Required(),
       F::Number("radius", &ObstacleSpec::radius, Positive(), "m", ""),
       F::Vector<2>("velocity", &ObstacleSpec::velocity, "[vx, vy]", MaxNorm(1.5), "m/s",
                    "NED; at most about the vehicles' top speed")});
  return table;
}

const Section<PassageSpec>& PassagesSchema() {
  using F = schema::Fields<PassageSpec>;
  static const Section<PassageSpec> table(
      "One straight narrow area each: walls parallel to start → end at ±width/2.",
      {F::Vector<2>("start", &PassageSpec::start, "[x, y]", Range(), "m",
                    "centre of the entrance, NED")
           .Required(),
       F::Vector<2>("end", &PassageSpec::end, "[x, y]", Range(), "m",
                    "centre of the exit, NED; not equal to `start`")
           .Required(),
       F::Number("width", &PassageSpec::width, Positive(), "m", "h; more than `delta`"),
       F::Number("delta", &PassageSpec::delta, NonNegative(), "m",
                 "Δ, the margin for the vehicles' size")});
  return table;
}

const Section<DisturbanceSpec>& DisturbanceSchema() {
  using F = schema::Fields<DisturbanceSpec>;
  static const Section<DisturbanceSpec> table(
      "What the plant adds to the vehicles' dynamics.",
      {F::Flag("paper_eq33", &DisturbanceSpec::paper_eq33,
               "the unmodelled dynamics f_i and the disturbance w_i(t) of eq. 33"),
       F::Vector<2>("current", &DisturbanceSpec::current, "[vx, vy]", Range(), "m/s",
                    "a constant current, NED")});
  return table;
}

const Section<SensorSpec>& SensorsSchema() {
  using F = schema::Fields<SensorSpec>;
  static const Section<SensorSpec> table(
      "What each drone's sensors see.",
      {F::Nested("camera", &SensorSpec::camera, Camera(), "neighbour observations"),
       F::Number("sonar_range_m", &SensorSpec::sonar_range_m, Positive(), "m",
                 "obstacles farther than this are not reported"),
       F::Number("passage_range_m", &SensorSpec::passage_range_m, Positive(), "m",
                 "passages farther ahead than this are not reported")});
  return table;
}

const Section<ChannelSpec>& ChannelSchema() {
  using F = schema::Fields<ChannelSpec>;
  static const Section<ChannelSpec> table(
      "The links between the world and the drones (see experiments.md); all transparent by "
      "default.",
      {F::Nested("camera", &ChannelSpec::camera, CameraLink(), "neighbour observations"),
       F::Nested("own_state", &ChannelSpec::own_state, OwnStateLink(), "own-state sensors"),
       F::Nested("acoustic", &ChannelSpec::acoustic, AcousticLink(), "acoustic messages")});
  return table;
}

}  // namespace shoal
