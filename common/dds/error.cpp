// SPDX-License-Identifier: Apache-2.0
#include "dds/error.hpp"

#include <utility>

namespace shoal::dds {
namespace {

std::string Message(dds_return_t rc, const std::string& call, std::string_view detail) {
  std::string msg = call;
  msg += " failed: ";
  msg += RetcodeText(rc);
  msg += " (rc ";
  msg += std::to_string(rc);
  msg += ')';
  if (!detail.empty()) {
    msg += ": ";
    msg += detail;
  }
  return msg;
}

}  // namespace

Error::Error(dds_return_t rc, std::string call, std::string_view detail)
    : std::runtime_error(Message(rc, call, detail)), rc_(rc), call_(std::move(call)) {}

std::string_view RetcodeText(dds_return_t rc) noexcept {
  // Cyclone's own examples pass the negated code; it accepts both signs.
  const char* text = dds_strretcode(rc < 0 ? -rc : rc);
  return text != nullptr ? std::string_view(text) : std::string_view("unknown return code");
}

}  // namespace shoal::dds
