// SPDX-License-Identifier: Apache-2.0
#include "view/view_channels.hpp"

namespace shoal::view {
namespace {

// JSON Schemas of the messages, brief: they name the fields a client relies
// on. Foxglove recognises its own types by the schema name.
constexpr std::string_view kSceneSchema = R"({"title":"shoal.ViewScene","type":"object",
"description":"The run's static scene, NED metres: obstacles (centre, radius, drift), passage walls, the reference path, the drones' ids.",
"required":["run_id","scenario","dt","steps","d_in","leader","drones","obstacles","walls","path","bounds"],
"properties":{"run_id":{"type":"string"},"scenario":{"type":"string"},"dt":{"type":"number"},
"steps":{"type":"integer"},"d_in":{"type":"number"},"leader":{"type":"integer"},
"drones":{"type":"array","items":{"type":"integer"}},"obstacles":{"type":"array"},
"walls":{"type":"array"},"path":{"type":"array"},"bounds":{"type":"object"}}})";

constexpr std::string_view kFrameSchema = R"({"title":"shoal.ViewFrame","type":"object",
"description":"The swarm at one step, NED metres and radians: each drone's pose, desired slot and mode, the near pairs.",
"required":["run_id","t","step","steps","state","drones","pairs","min_pair","obstacles","misses","lost"],
"properties":{"run_id":{"type":"string"},"t":{"type":"number"},"step":{"type":"integer"},
"steps":{"type":"integer"},"state":{"type":"string"},
"drones":{"type":"array","items":{"type":"object","required":["id","x","y","z","psi","u","slot","mode","leading"],
"properties":{"id":{"type":"integer"},"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},
"psi":{"type":"number"},"u":{"type":"number"},"slot":{"type":["object","null"]},
"mode":{"enum":["starting","ready","armed","leading","stale","failsafe","disarmed","lost","done"]},
"leading":{"type":"boolean"}}}},
"pairs":{"type":"array"},"min_pair":{"type":["object","null"]},"obstacles":{"type":"array"},
"misses":{"type":"integer"},"lost":{"type":"integer"}}})";

constexpr std::string_view kLogSchema = R"({"title":"foxglove.Log","type":"object",
"properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},
"level":{"type":"integer"},"message":{"type":"string"},"name":{"type":"string"},
"file":{"type":"string"},"line":{"type":"integer"}}})";

constexpr std::string_view kSceneUpdateSchema = R"({"title":"foxglove.SceneUpdate","type":"object",
"properties":{"deletions":{"type":"array"},"entities":{"type":"array","items":{"type":"object",
"properties":{"timestamp":{"type":"object"},"frame_id":{"type":"string"},"id":{"type":"string"},
"lifetime":{"type":"object"},"frame_locked":{"type":"boolean"},"metadata":{"type":"array"},
"arrows":{"type":"array"},"cubes":{"type":"array"},"spheres":{"type":"array"},
"cylinders":{"type":"array"},"lines":{"type":"array"},"triangles":{"type":"array"},
"texts":{"type":"array"},"models":{"type":"array"}}}}}})";

constexpr std::string_view kTransformsSchema =
    R"({"title":"foxglove.FrameTransforms","type":"object",
"properties":{"transforms":{"type":"array","items":{"type":"object","properties":{
"timestamp":{"type":"object"},"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},
"translation":{"type":"object"},"rotation":{"type":"object"}}}}}})";

const std::array<ViewChannelInfo, 5> kChannels{{
    {ViewChannel::kScene, "/shoal/view/scene", "shoal.ViewScene", kSceneSchema, true},
    {ViewChannel::kFrame, "/shoal/view/frame", "shoal.ViewFrame", kFrameSchema, false},
    {ViewChannel::kEvents, "/shoal/events", "foxglove.Log", kLogSchema, false},
    {ViewChannel::kFoxgloveScene, "/foxglove/scene", "foxglove.SceneUpdate", kSceneUpdateSchema,
     false},
    {ViewChannel::kFoxgloveTf, "/foxglove/tf", "foxglove.FrameTransforms", kTransformsSchema,
     false},
}};

}  // namespace

const std::array<ViewChannelInfo, 5>& ViewChannels() noexcept { return kChannels; }

const ViewChannelInfo& Info(ViewChannel c) noexcept {
  return kChannels[static_cast<std::size_t>(c)];
}

}  // namespace shoal::view
