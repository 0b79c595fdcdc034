// SPDX-License-Identifier: Apache-2.0
#pragma once
// Typed data reader.

#include <dds/dds.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <thread>

#include "dds/entity.hpp"
#include "dds/qos.hpp"
#include "dds/sample.hpp"
#include "dds/topic.hpp"

namespace shoal::dds {

/// Largest number of samples one Take call moves (bounded so the call needs
/// no allocation).
inline constexpr std::size_t kMaxTakeBatch = 64;

/// Reader of T on a topic. `parent` is a Participant (default partition) or a
/// Subscriber (its partitions). Without a QoS the reader inherits the topic's.
///
/// Memory: samples are taken into caller-owned storage (Sample<T>,
/// SampleBuffer<T, N>, or raw T that the caller frees with FreeContents):
/// Cyclone deserialises into them and reuses their sequence buffers, so the
/// loop does not allocate once the buffers have grown (see sample.hpp).
/// Take calls never throw; they return a count or a negative code.
template <typename T>
class Reader : public Entity {
 public:
  Reader(const Entity& parent, const Topic<T>& topic)
      : Entity(dds_create_reader(parent.handle(), topic.handle(), nullptr, nullptr),
               "dds_create_reader(" + topic.name() + ")") {}
  Reader(const Entity& parent, const Topic<T>& topic, const Qos& qos)
      : Entity(dds_create_reader(parent.handle(), topic.handle(), qos.get(), nullptr),
               "dds_create_reader(" + topic.name() + ")") {}

  /// Takes up to min(samples.size(), infos.size(), kMaxTakeBatch) samples of
  /// any state. Returns the number taken (0 when none) or a negative code.
  /// Entries with infos[i].valid_data == false carry only the key (instance
  /// disposed, or no writers left); skip their data.
  std::int32_t TakeInto(std::span<T> samples, std::span<dds_sample_info_t> infos) noexcept {
    const std::size_t n = std::min({samples.size(), infos.size(), kMaxTakeBatch});
    if (n == 0) return 0;
    std::array<void*, kMaxTakeBatch> ptrs;
    for (std::size_t i = 0; i < n; ++i) ptrs[i] = &samples[i];
    return dds_take(handle(), ptrs.data(), infos.data(), n, static_cast<std::uint32_t>(n));
  }
  template <std::size_t N>
  std::int32_t TakeInto(SampleBuffer<T, N>& buffer) noexcept {
    return TakeInto(std::span<T>(buffer.samples()), std::span<dds_sample_info_t>(buffer.infos()));
  }

  /// Takes the oldest sample with valid data into `sample` (and its info into
  /// *info when given), discarding key-only samples on the way. Returns 1
  /// when a sample was taken, 0 when none is available (the contents of
  /// `sample` are then unspecified, but still owned), or a negative code.
  std::int32_t TakeOne(T& sample, dds_sample_info_t* info = nullptr) noexcept {
    dds_sample_info_t local{};
    dds_sample_info_t& si = info != nullptr ? *info : local;
    for (;;) {
      void* ptr = &sample;
      const dds_return_t n = dds_take(handle(), &ptr, &si, 1, 1);
      if (n <= 0) return n;
      if (si.valid_data) return 1;
    }
  }
  std::int32_t TakeOne(Sample<T>& sample) noexcept { return TakeOne(sample.get(), &sample.info()); }

  /// Number of writers currently matched, or a negative code.
  std::int32_t MatchedWriters() const noexcept {
    dds_subscription_matched_status_t status{};
    const dds_return_t rc = dds_get_subscription_matched_status(handle(), &status);
    return rc < 0 ? rc : static_cast<std::int32_t>(status.current_count);
  }

  /// Liveliness of the matched writers (alive_count, not_alive_count, and
  /// the changes since the last call). Returns DDS_RETCODE_OK or a negative code.
  dds_return_t LivelinessChanged(dds_liveliness_changed_status_t& status) noexcept {
    return dds_get_liveliness_changed_status(handle(), &status);
  }

  /// Set-up helper: polls until at least `count` writers matched or `timeout`
  /// passed. Returns whether they did.
  bool WaitForWriters(std::int32_t count, std::chrono::nanoseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (MatchedWriters() < count) {
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }
};

}  // namespace shoal::dds
