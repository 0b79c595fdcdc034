// SPDX-License-Identifier: Apache-2.0
#pragma once
// What a binary was built from: the project's version (CMake's
// project(VERSION)) and the git commit of the tree (common/cli/build_info.cmake).

namespace shoal::cli {

/// "0.1.0".
const char* Version() noexcept;
/// The full commit hash, with "-dirty" when tracked files differed from it,
/// or "unknown" (built outside a git checkout and not told).
const char* GitCommit() noexcept;

}  // namespace shoal::cli
