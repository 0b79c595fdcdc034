// SPDX-License-Identifier: Apache-2.0
#pragma once
// Owners of IDL sample memory.
//
// An IDL-generated C struct with sequences holds heap buffers (dds_alloc).
// Reader<T>::Take* deserialises into caller-provided samples: Cyclone reuses
// (and grows when needed) the buffers a sample already owns, so a sample that
// is taken into again and again allocates only on the first, largest sample:
// the control loop stays allocation-free after warm-up. The owners below free
// those buffers exactly once, with dds_sample_free(..., DDS_FREE_CONTENTS).
// (Measured with valgrind: a take into a reused Sample<shoal_Measurement>
// allocates nothing; each dds_write allocates Cyclone's serialised copy, two
// blocks, inside Cyclone.)
//
// A raw T handed to the reader must be zero-initialised (T t{}) or previously
// filled by a take, and its contents freed with FreeContents().

#include <dds/dds.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include "dds/qos.hpp"

namespace shoal::dds {

/// Frees the heap contents of a sample (sequences, unbounded strings) and
/// zeroes it; the sample itself is not freed.
template <typename T>
void FreeContents(T& sample, const dds_topic_descriptor_t* descriptor) noexcept {
  static_assert(std::is_trivially_copyable_v<T>, "T must be an IDL-generated C struct");
  dds_sample_free(&sample, descriptor, DDS_FREE_CONTENTS);
  sample = T{};
}

/// Ensures the IDL sequence `seq` can hold `capacity` elements without
/// allocating, for samples built by a writer. Allocates (dds_alloc, owned by
/// the sequence: _release = true) only when the current buffer is smaller.
/// Returns the buffer, or nullptr if the allocation failed. Does not change
/// _length. Call once with the IDL bound at start-up to keep the loop
/// allocation-free.
template <typename Seq>
auto ReserveSequence(Seq& seq, std::uint32_t capacity) noexcept -> decltype(seq._buffer) {
  using Elem = std::remove_pointer_t<decltype(seq._buffer)>;
  if (seq._buffer != nullptr && seq._maximum >= capacity) return seq._buffer;
  void* mem = dds_alloc(static_cast<std::size_t>(capacity) * sizeof(Elem));
  if (mem == nullptr) return nullptr;
  if (seq._release && seq._buffer != nullptr) dds_free(seq._buffer);
  seq._buffer = static_cast<Elem*>(mem);
  seq._maximum = capacity;
  seq._release = true;
  return seq._buffer;
}

/// One sample of T with its sample info; frees its contents on destruction.
/// Move-only.
template <typename T>
class Sample {
  static_assert(std::is_trivially_copyable_v<T>, "T must be an IDL-generated C struct");

 public:
  Sample() noexcept requires KnownTopic<T> : descriptor_(TopicTraits<T>::kDescriptor) {}
  explicit Sample(const dds_topic_descriptor_t* descriptor) noexcept : descriptor_(descriptor) {}

  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  Sample(Sample&& other) noexcept
      : descriptor_(other.descriptor_), sample_(other.sample_), info_(other.info_) {
    other.sample_ = T{};
  }
  Sample& operator=(Sample&& other) noexcept {
    if (this != &other) {
      FreeContents(sample_, descriptor_);
      descriptor_ = other.descriptor_;
      sample_ = other.sample_;
      info_ = other.info_;
      other.sample_ = T{};
    }
    return *this;
  }
  ~Sample() { FreeContents(sample_, descriptor_); }

  T& operator*() noexcept { return sample_; }
  const T& operator*() const noexcept { return sample_; }
  T* operator->() noexcept { return &sample_; }
  const T* operator->() const noexcept { return &sample_; }
  T& get() noexcept { return sample_; }
  const T& get() const noexcept { return sample_; }

  /// Info of the last sample taken into this one.
  dds_sample_info_t& info() noexcept { return info_; }
  const dds_sample_info_t& info() const noexcept { return info_; }

  const dds_topic_descriptor_t* descriptor() const noexcept { return descriptor_; }

 private:
  const dds_topic_descriptor_t* descriptor_;
  T sample_{};
  dds_sample_info_t info_{};
};

/// N samples of T with their infos, for Reader<T>::TakeInto; frees their
/// contents on destruction. Move-only. Large: keep it as a member or static,
/// not on a small thread stack.
template <typename T, std::size_t N>
class SampleBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "T must be an IDL-generated C struct");
  static_assert(N > 0);

 public:
  SampleBuffer() noexcept requires KnownTopic<T> : descriptor_(TopicTraits<T>::kDescriptor) {}
  explicit SampleBuffer(const dds_topic_descriptor_t* descriptor) noexcept
      : descriptor_(descriptor) {}

  SampleBuffer(const SampleBuffer&) = delete;
  SampleBuffer& operator=(const SampleBuffer&) = delete;
  SampleBuffer(SampleBuffer&& other) noexcept
      : descriptor_(other.descriptor_), samples_(other.samples_), infos_(other.infos_) {
    other.samples_.fill(T{});
  }
  SampleBuffer& operator=(SampleBuffer&& other) noexcept {
    if (this != &other) {
      FreeAll();
      descriptor_ = other.descriptor_;
      samples_ = other.samples_;
      infos_ = other.infos_;
      other.samples_.fill(T{});
    }
    return *this;
  }
  ~SampleBuffer() { FreeAll(); }

  static constexpr std::size_t capacity() noexcept { return N; }

  T& operator[](std::size_t i) noexcept { return samples_[i]; }
  const T& operator[](std::size_t i) const noexcept { return samples_[i]; }
  const dds_sample_info_t& info(std::size_t i) const noexcept { return infos_[i]; }

  std::span<T, N> samples() noexcept { return samples_; }
  std::span<dds_sample_info_t, N> infos() noexcept { return infos_; }

  const dds_topic_descriptor_t* descriptor() const noexcept { return descriptor_; }

 private:
  void FreeAll() noexcept {
    for (T& s : samples_) FreeContents(s, descriptor_);
  }

  const dds_topic_descriptor_t* descriptor_;
  std::array<T, N> samples_{};
  std::array<dds_sample_info_t, N> infos_{};
};

}  // namespace shoal::dds
