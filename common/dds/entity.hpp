// SPDX-License-Identifier: Apache-2.0
#pragma once
// Owning handle of a Cyclone DDS entity.

#include <dds/dds.h>

#include <string_view>
#include <utility>

#include "dds/error.hpp"

namespace shoal::dds {

/// Move-only owner of a dds_entity_t; dds_delete()s it on destruction.
///
/// Deleting an entity deletes its children (a participant deletes its topics,
/// readers, writers, waitsets); a child deleted that way is simply gone and
/// its owner's later dds_delete is a harmless no-op error. Declare owners so
/// that children are destroyed first (participant, then topic, then writer):
/// C++ destroys members and locals in reverse order.
class Entity {
 public:
  Entity() noexcept = default;
  /// Takes ownership of `handle` (must be a valid entity handle, > 0).
  explicit Entity(dds_entity_t handle) noexcept : handle_(handle) {}
  /// Takes ownership of the result of a create call; throws Error(rc, what)
  /// when it is negative.
  Entity(dds_entity_t handle_or_rc, std::string_view what) : handle_(Check(handle_or_rc, what)) {}

  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }
  ~Entity() { reset(); }

  /// The Cyclone handle, for C API calls the wrappers do not cover.
  dds_entity_t handle() const noexcept { return handle_; }
  explicit operator bool() const noexcept { return handle_ > 0; }

  /// Deletes the entity now (and its children).
  void reset() noexcept {
    if (handle_ > 0) (void)dds_delete(handle_);
    handle_ = 0;
  }
  /// Gives up ownership without deleting.
  [[nodiscard]] dds_entity_t release() noexcept { return std::exchange(handle_, 0); }

 private:
  dds_entity_t handle_ = 0;
};

}  // namespace shoal::dds
