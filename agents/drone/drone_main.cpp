// shoal-drone --id N: one drone's on-board computer.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdlib>
#include <exception>
#include <iostream>

#include "app/process.hpp"
#include "app/security_options.hpp"
#include "dds/shoal_dds.hpp"
#include "drone_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "shoal-drone: one drone's on-board computer. Runs the DANNC controller on its own "
      "Measurement (DDS partition drone/<id>) and publishes its ThrustCommand, AcousticOut, "
      "DroneTelemetry and DroneStatus. Configured and started by shoal-supervisor."};
  shoal::app::DroneOptions opt;
  std::string level = "info";
  int domain = 0;
  double lease_ms = 500.0;
  bool list_topics = false;
  app.add_option("--id", opt.id, "drone id (as in the scenario)")->check(CLI::Range(1, 1000000));
  app.add_option("--domain", domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--log-level", level, "trace, debug, info, warn, error, critical, off")
      ->capture_default_str();
  app.add_option("--lease-ms", lease_ms,
                 "liveliness lease of every topic that has one (ms; the same on every process): a "
                 "peer silent this long is lost")
      ->check(CLI::Range(10.0, 60000.0))
      ->capture_default_str();
  app.add_option("--match-timeout-s", opt.match_timeout_s,
                 "wait this long for the plant and the supervisor after CONFIGURE")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--idle-timeout-s", opt.idle_timeout_s,
                 "while running, give up (FAILSAFE, exit 1) after this long without a measurement")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_flag("--list-topics", list_topics, "print the topic table and exit");
  shoal::app::SecurityOptions security;
  shoal::app::AddSecurityOptions(app, security);
  CLI11_PARSE(app, argc, argv);
  if (list_topics) {
    std::cout << shoal::dds::TopicTable();
    return 0;
  }
  if (opt.id <= 0) {
    std::cerr << "shoal-drone: --id is required (a positive drone id)\n";
    return 2;
  }
  try {
    shoal::app::SetupLogging("drone " + std::to_string(opt.id), level);
  } catch (const std::exception& e) {
    std::cerr << "shoal-drone: " << e.what() << "\n";
    return 2;
  }
  opt.domain = domain;
  try {
    opt.security = shoal::app::LoadSecurity(security, "drone-" + std::to_string(opt.id));
  } catch (const shoal::dds::SecurityError& e) {
    spdlog::critical("DDS Security: {}", e.what());
    return 2;
  }
  opt.liveliness_lease = static_cast<dds_duration_t>(lease_ms * 1e6);
  try {
    std::atomic<shoal::app::DroneNode*> node_ptr{nullptr};
    std::atomic<bool> interrupted{false};
    shoal::dds::SignalWatcher signals([&](int) {
      interrupted = true;
      if (auto* n = node_ptr.load()) n->Wake();
    });
    shoal::app::DroneNode node(opt);
    node_ptr = &node;
    if (interrupted) node.Wake();
    const int rc = node.Run();
    node_ptr = nullptr;
    return rc;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}
