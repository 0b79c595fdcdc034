// SPDX-License-Identifier: Apache-2.0
#include "listen_address.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <stdexcept>

namespace shoal::view {
namespace {

bool IsAddress(int family, const std::string& text) {
  std::array<unsigned char, 16> buffer{};
  return inet_pton(family, text.c_str(), buffer.data()) == 1;
}

std::uint16_t ParsePort(std::string_view text, std::string_view port) {
  if (port.empty())
    throw std::invalid_argument(fmt::format("listen address \"{}\": missing port", text));
  const bool digits =
      std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!digits) {
    throw std::invalid_argument(
        fmt::format("listen address \"{}\": port \"{}\" is not a number", text, port));
  }
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (ec != std::errc{} || end != port.data() + port.size() || value > 65535) {
    throw std::invalid_argument(
        fmt::format("listen address \"{}\": port {} out of range (0-65535)", text, port));
  }
  return static_cast<std::uint16_t>(value);
}

}  // namespace

ListenAddress ParseListen(std::string_view text) {
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos) {
    throw std::invalid_argument(
        fmt::format("listen address \"{}\": missing port (expected ADDR:PORT)", text));
  }
  std::string_view host = text.substr(0, colon);
  ListenAddress out;
  out.port = ParsePort(text, text.substr(colon + 1));
  if (host.empty()) {
    throw std::invalid_argument(
        fmt::format("listen address \"{}\": missing address (expected ADDR:PORT)", text));
  }
  const bool bracketed = host.size() >= 2 && host.front() == '[' && host.back() == ']';
  if (bracketed) {
    out.address = std::string(host.substr(1, host.size() - 2));
    if (IsAddress(AF_INET6, out.address)) return out;
  } else if (host.find(':') != std::string_view::npos) {
    throw std::invalid_argument(
        fmt::format("listen address \"{}\": an IPv6 address needs brackets ([::1]:8765)", text));
  } else if (host == "localhost") {
    out.address = "127.0.0.1";
    return out;
  } else {
    out.address = std::string(host);
    if (IsAddress(AF_INET, out.address)) return out;
  }
  throw std::invalid_argument(fmt::format(
      "listen address \"{}\": bad address \"{}\" (expected an IPv4 address, [IPv6] or localhost)",
      text, host));
}

std::string FormatListen(std::string_view address, std::uint16_t port) {
  if (address.find(':') != std::string_view::npos) return fmt::format("[{}]:{}", address, port);
  return fmt::format("{}:{}", address, port);
}

}  // namespace shoal::view
