// SPDX-License-Identifier: Apache-2.0
#pragma once
// DDS Security for a shoal participant: the files of one identity in a
// keystore (deploy/keystore.py), their checks before any participant
// exists, and the Cyclone "dds.sec.*" QoS properties that turn the three
// OMG plugins (authentication, access control, cryptography) on.
//
// Cyclone itself refuses a bad chain, signature or validity, but only says so
// in its log and with a generic return code; CheckSecurity says which file is
// wrong and why, and also refuses what Cyclone would accept: a certificate or
// permissions grant that ends within the margin (a run must not lose its
// credentials mid-mission) and a private key others can read.

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "dds/qos.hpp"

namespace shoal::dds {

/// A security problem, naming the file and what is wrong with it.
class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The six files of one participant's identity.
struct SecurityFiles {
  std::filesystem::path identity_ca;     ///< PEM, the CA that issued every identity
  std::filesystem::path certificate;     ///< PEM, this participant's identity
  std::filesystem::path private_key;     ///< PEM, its key (mode 0600)
  std::filesystem::path permissions_ca;  ///< PEM, the CA that signed the documents
  std::filesystem::path governance;      ///< S/MIME, the domain's rules
  std::filesystem::path permissions;     ///< S/MIME, this participant's grant
};

/// The files of identity `name` ("plant", "supervisor", "drone-<id>") in a
/// keystore folder laid out by deploy/keystore.py.
SecurityFiles KeystoreFiles(const std::filesystem::path& keystore, std::string_view name);

/// What CheckSecurity found valid, for the log.
struct SecurityCheck {
  std::string subject;                              ///< the certificate's subject
  std::chrono::system_clock::time_point not_after;  ///< the earlier of certificate and grant
};

/// Checks, before any participant exists: every file present and readable,
/// the private key not readable by group or others, the certificate issued by
/// the identity CA and valid now, both documents signed by the permissions CA,
/// and neither the certificate nor the permissions grant ending within
/// `margin` from now. Throws SecurityError naming the file and the reason.
SecurityCheck CheckSecurity(const SecurityFiles& files, std::chrono::seconds margin);

/// Sets the dds.sec.* properties (plugins and files) on a participant QoS.
void ApplySecurity(const SecurityFiles& files, Qos& qos);

}  // namespace shoal::dds
