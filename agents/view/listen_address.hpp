// SPDX-License-Identifier: Apache-2.0
#pragma once
// The address a server listens on, as given on a command line: ADDR:PORT.

#include <cstdint>
#include <string>
#include <string_view>

namespace shoal::view {

struct ListenAddress {
  std::string address;  // numeric, IPv6 without brackets: "127.0.0.1", "::1"
  std::uint16_t port = 0;
};

/// Parses "ADDR:PORT": ADDR an IPv4 address (127.0.0.1, 0.0.0.0 for every
/// interface), an IPv6 address in brackets ([::1]) or localhost (127.0.0.1);
/// PORT 0-65535 (0: any free port). Throws std::invalid_argument naming the
/// text and what is wrong with it (missing port, port not a number or out of
/// range, missing or bad address).
ListenAddress ParseListen(std::string_view text);

/// "127.0.0.1:8765", "[::1]:8765".
std::string FormatListen(std::string_view address, std::uint16_t port);

}  // namespace shoal::view
