// SPDX-License-Identifier: Apache-2.0
#pragma once
// The start-up every shoal process shares: the common flags (--domain,
// --log-level, --lease-ms, --list-topics, DDS Security), logging and the
// security check before any DDS entity exists, and the node's life under a
// signal watcher. A process's main adds its own flags and calls these.
//
// Exit codes (every process): 0 done, 1 a run-time failure (DDS, I/O), 2 bad
// command line, scenario or credentials, 130 interrupted; the supervisor adds
// the verdict's 3 (failed) and 4 (degraded).

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <exception>
#include <iostream>
#include <optional>
#include <string>

#include "app/process.hpp"
#include "app/security_options.hpp"
#include "dds/shoal_dds.hpp"
#include "scenario/scenario.hpp"

namespace shoal::app {

struct CommonOptions {
  int domain = 0;
  std::string log_level = "info";
  double lease_ms = 500.0;
  bool list_topics = false;
  SecurityOptions security;
};

inline void AddCommonOptions(CLI::App& app, CommonOptions& o) {
  app.add_option("--domain", o.domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error, critical, off")
      ->capture_default_str();
  app.add_option("--lease-ms", o.lease_ms,
                 "liveliness lease of every topic that has one (ms; the same on every process): a "
                 "peer silent this long is lost")
      ->check(CLI::Range(10.0, 60000.0))
      ->capture_default_str();
  app.add_flag("--list-topics", o.list_topics, "print the topic table and exit");
  AddSecurityOptions(app, o.security);
}

/// What the common flags give every node's options.
struct NodeStart {
  dds_domainid_t domain = 0;
  dds_duration_t liveliness_lease = dds::kDefaultLivelinessLease;
  std::optional<dds::SecurityFiles> security;
};

/// Sets up logging as `log_name` and checks the credentials of `identity`.
/// Returns the start, or nothing after printing why the process cannot
/// start (exit with 2).
inline std::optional<NodeStart> Start(const std::string& program, const std::string& log_name,
                                      const std::string& identity, const CommonOptions& o) {
  try {
    SetupLogging(log_name, o.log_level);
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return std::nullopt;
  }
  NodeStart s;
  s.domain = static_cast<dds_domainid_t>(o.domain);
  s.liveliness_lease = static_cast<dds_duration_t>(o.lease_ms * 1e6);
  try {
    s.security = LoadSecurity(o.security, identity);
  } catch (const dds::SecurityError& e) {
    spdlog::critical("DDS Security: {}", e.what());
    return std::nullopt;
  }
  return s;
}

/// Creates the node and runs it until it ends or a signal wakes it (SIGINT,
/// SIGTERM: Wake, then Run returns 130). Returns Run's exit code, 2 for an
/// invalid scenario, 1 for any other failure (logged).
template <typename Node, typename Options>
int RunNode(const std::string& program, const Options& options) {
  try {
    std::atomic<Node*> node_ptr{nullptr};
    std::atomic<bool> interrupted{false};
    dds::SignalWatcher signals([&](int) {
      interrupted = true;
      if (auto* n = node_ptr.load()) n->Wake();
    });
    Node node(options);
    node_ptr = &node;
    if (interrupted) node.Wake();
    const int rc = node.Run();
    node_ptr = nullptr;
    return rc;
  } catch (const ScenarioError& e) {
    std::cerr << program << ": invalid scenario: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}

}  // namespace shoal::app
