// SPDX-License-Identifier: Apache-2.0
#include "cli/command_line.hpp"

#include <fmt/format.h>

#include "cli/build_info.hpp"

namespace shoal::cli {

const char* Version() noexcept { return SHOAL_VERSION; }

std::string VersionText(const std::string& program) {
  return fmt::format("{} {} (shoal, commit {})", program, Version(), GitCommit());
}

std::optional<int> Parse(CLI::App& app, const std::string& program, int argc, char** argv) {
  app.set_version_flag("--version", VersionText(program), "print the version and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help, version and flags that answer (CLI::Success) print to stdout and
    // end well; the rest print the reason to stderr and are bad input.
    const int code = app.exit(e);
    return code == static_cast<int>(CLI::ExitCodes::Success) ? 0 : kExitBadInput;
  }
  return std::nullopt;
}

}  // namespace shoal::cli
