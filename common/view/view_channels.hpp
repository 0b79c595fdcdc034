// SPDX-License-Identifier: Apache-2.0
#pragma once
// The view channels: JSON messages for the built-in page and for Foxglove,
// the same in a run's run.mcap and on shoal-view's WebSocket.

#include <array>
#include <string_view>

namespace shoal::view {

enum class ViewChannel { kScene, kFrame, kEvents, kFoxgloveScene, kFoxgloveTf };

struct ViewChannelInfo {
  ViewChannel channel;
  std::string_view topic;
  std::string_view schema_name;
  std::string_view schema;  ///< JSON Schema (schema encoding "jsonschema")
  bool latched;             ///< a new subscriber gets the last message at once
};

/// Every view channel (message encoding "json").
const std::array<ViewChannelInfo, 5>& ViewChannels() noexcept;
const ViewChannelInfo& Info(ViewChannel c) noexcept;

}  // namespace shoal::view
