// SPDX-License-Identifier: Apache-2.0
#pragma once
// Typed data writer.

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <thread>

#include "dds/entity.hpp"
#include "dds/qos.hpp"
#include "dds/topic.hpp"

namespace shoal::dds {

/// Writer of T on a topic. `parent` is a Participant (default partition) or a
/// Publisher (its partitions). Without a QoS the writer inherits the topic's.
template <typename T>
class Writer : public Entity {
 public:
  Writer(const Entity& parent, const Topic<T>& topic)
      : Entity(dds_create_writer(parent.handle(), topic.handle(), nullptr, nullptr),
               "dds_create_writer(" + topic.name() + ")") {}
  Writer(const Entity& parent, const Topic<T>& topic, const Qos& qos)
      : Entity(dds_create_writer(parent.handle(), topic.handle(), qos.get(), nullptr),
               "dds_create_writer(" + topic.name() + ")") {}

  /// Publishes `sample` (serialised at once; the caller keeps ownership).
  /// Returns DDS_RETCODE_OK or a negative code (e.g. DDS_RETCODE_TIMEOUT when
  /// a reliable history stayed full for max_blocking_time). Never throws.
  dds_return_t Write(const T& sample) noexcept { return dds_write(handle(), &sample); }

  /// Disposes the instance whose key fields `key_sample` holds.
  dds_return_t Dispose(const T& key_sample) noexcept { return dds_dispose(handle(), &key_sample); }

  /// Number of readers currently matched, or a negative code.
  std::int32_t MatchedReaders() const noexcept {
    dds_publication_matched_status_t status{};
    const dds_return_t rc = dds_get_publication_matched_status(handle(), &status);
    return rc < 0 ? rc : static_cast<std::int32_t>(status.current_count);
  }

  /// Set-up helper: polls until at least `count` readers matched or `timeout`
  /// passed. Returns whether they did. A match does not prove that the
  /// reader's side has matched too: handshake before relying on volatile
  /// samples (docs/dds-notes.md).
  bool WaitForReaders(std::int32_t count, std::chrono::nanoseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (MatchedReaders() < count) {
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }
};

}  // namespace shoal::dds
