// SPDX-License-Identifier: Apache-2.0
#pragma once
// Small pieces every shoal process shares: log level parsing, the run-clock
// helpers, and the domain-id check. No control logic here.

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace shoal::app {

/// spdlog level from its name (trace, debug, info, warn, error, critical,
/// off); throws std::invalid_argument naming the value otherwise.
inline spdlog::level::level_enum ParseLogLevel(const std::string& name) {
  const auto level = spdlog::level::from_str(name);
  if (level == spdlog::level::off && name != "off") {
    throw std::invalid_argument("--log-level '" + name +
                                "': expected trace, debug, info, warn, error, critical or off");
  }
  return level;
}

/// Sets the default logger's level and a pattern naming the process.
inline void SetupLogging(const std::string& process, const std::string& level) {
  spdlog::set_level(ParseLogLevel(level));
  spdlog::set_pattern("[%H:%M:%S.%e] [" + process + "] [%^%l%$] %v");
}

/// Monotonic wall clock in nanoseconds.
inline std::int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace shoal::app
