// SPDX-License-Identifier: Apache-2.0
#pragma once
// The shipped IDL text of every topic type (generated from the .idl files).

#include <span>
#include <string_view>

namespace shoal::idl {

struct IdlFile {
  std::string_view name;  ///< "ground_truth.idl"
  std::string_view text;  ///< its whole text
};

std::span<const IdlFile> IdlFiles() noexcept;

/// The text of the file that defines the struct `type` ("shoal::GroundTruth"
/// or "GroundTruth"): a complete IDL document with the type's dependencies.
/// Empty when no file defines it.
std::string_view IdlTextOf(std::string_view type) noexcept;

}  // namespace shoal::idl
