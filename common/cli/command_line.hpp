// SPDX-License-Identifier: Apache-2.0
#pragma once
// The command-line conventions of every shoal executable: `--version`, and
// the exit statuses of a command line that ends the program before it runs —
// 0 after --help or --version, 2 for a bad flag, value or missing file
// (CLI11's own codes, 105 to 114, never reach the shell).

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

namespace shoal::cli {

/// The exit status of a command line that is not good (every executable's
/// "bad input").
inline constexpr int kExitBadInput = 2;

/// "shoal-plant 0.1.0 (shoal, commit 0123…)", as --version prints it.
std::string VersionText(const std::string& program);

/// Adds --version (printing VersionText(program)) and parses. Returns the
/// status to exit with now — 0 after --help, --version or another flag that
/// answered and threw CLI::Success, 2 after printing what was wrong — or
/// nothing when the program goes on.
std::optional<int> Parse(CLI::App& app, const std::string& program, int argc, char** argv);

}  // namespace shoal::cli
