// SPDX-License-Identifier: Apache-2.0
#pragma once
// The DDS Security flags every shoal process takes (--keystore,
// --keystore-margin-h), and their check before the participant exists.

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <optional>
#include <string>

#include "dds/security.hpp"

namespace shoal::app {

struct SecurityOptions {
  std::string keystore;   ///< empty: no DDS Security
  double margin_h = 1.0;  ///< refuse credentials that end within this many hours
};

inline void AddSecurityOptions(CLI::App& app, SecurityOptions& o) {
  app.add_option("--keystore", o.keystore,
                 "run with DDS Security, with this process's identity from a keystore made by "
                 "deploy/keystore.py (identity_ca.pem, permissions_ca.pem, governance.p7s, "
                 "<name>/{cert.pem,key.pem,permissions.p7s})");
  app.add_option("--keystore-margin-h", o.margin_h,
                 "refuse to start when the certificate or the permissions end within this "
                 "many hours")
      ->check(CLI::Range(0.0, 87600.0))
      ->capture_default_str();
}

/// The checked files of identity `name`, or nothing without --keystore.
/// Throws dds::SecurityError naming the file and the problem.
inline std::optional<dds::SecurityFiles> LoadSecurity(const SecurityOptions& o,
                                                      const std::string& name) {
  if (o.keystore.empty()) return std::nullopt;
  std::error_code ec;
  if (!std::filesystem::is_directory(o.keystore, ec)) {
    throw dds::SecurityError("--keystore " + o.keystore + ": " +
                             (ec ? ec.message() : std::string("no such folder")));
  }
  dds::SecurityFiles files = dds::KeystoreFiles(o.keystore, name);
  const auto margin = std::chrono::seconds(std::llround(o.margin_h * 3600.0));
  const dds::SecurityCheck c = dds::CheckSecurity(files, margin);
  const std::time_t end = std::chrono::system_clock::to_time_t(c.not_after);
  char when[32];
  std::tm tm{};
  gmtime_r(&end, &tm);
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", &tm);
  spdlog::info("DDS Security: identity {} from {}, valid until {}", c.subject, o.keystore, when);
  return files;
}

}  // namespace shoal::app
