// SPDX-License-Identifier: Apache-2.0
#pragma once
// Error handling of the DDS wrappers.
//
// Set-up calls (creating participants, topics, readers, writers, conditions)
// throw dds::Error: a process that cannot set up its DDS entities cannot run.
// Calls made inside a control loop (Write, Take, Wait) never throw; they
// return the Cyclone return code (negative on error) for the caller to count
// or log at a limited rate (docs/contributing.md, "Errors").

#include <dds/dds.h>

#include <stdexcept>
#include <string>
#include <string_view>

namespace shoal::dds {

/// A failed Cyclone DDS call. what() reads
///   "<call> failed: <dds_strretcode(-rc)> (rc <rc>)[: <detail>]"
/// e.g. "dds_create_participant(domain 300) failed: Error (rc -1)".
class Error : public std::runtime_error {
 public:
  Error(dds_return_t rc, std::string call, std::string_view detail = {});

  /// The (negative) Cyclone return code, e.g. DDS_RETCODE_BAD_PARAMETER.
  dds_return_t code() const noexcept { return rc_; }
  /// The call that failed, with its key arguments, e.g. "dds_create_domain(domain 151)".
  const std::string& call() const noexcept { return call_; }

 private:
  dds_return_t rc_;
  std::string call_;
};

/// Cyclone's text for a return code (accepts negative codes and handles).
std::string_view RetcodeText(dds_return_t rc) noexcept;

/// Set-up helper: returns `rc` (a handle or a non-negative code) unchanged,
/// throws Error(rc, what) when it is negative. Not for the control loop.
inline dds_return_t Check(dds_return_t rc, std::string_view what) {
  if (rc < 0) throw Error(rc, std::string(what));
  return rc;
}

}  // namespace shoal::dds
