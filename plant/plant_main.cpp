// shoal-plant: the simulated world behind DDS.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <exception>
#include <iostream>

#include "app/process.hpp"
#include "app/security_options.hpp"
#include "dds/shoal_dds.hpp"
#include "plant_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "shoal-plant: integrates every vehicle's dynamics, injects the disturbances, produces "
      "each drone's Measurement and carries the acoustic channel. Configured and started by "
      "shoal-supervisor."};
  shoal::app::PlantOptions opt;
  std::string level = "info";
  int domain = 0;
  double lease_ms = 500.0;
  bool list_topics = false;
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
  app.add_option("--step-timeout-s", opt.step_timeout_s,
                 "lockstep: wall-clock wait for each drone's command before counting a miss")
      ->check(CLI::Range(0.001, 600.0))
      ->capture_default_str();
  app.add_option("--lost-after", opt.lost_after_misses,
                 "lockstep: consecutive misses after which a drone is lost (no longer awaited)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--thrust-timeout-s", opt.thrust_timeout_s,
                 "realtime: zero thrust for a drone whose last command is older than this "
                 "(run time, s) until it answers again")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  app.add_option("--stop-timeout-s", opt.stop_timeout_s,
                 "after the run, wait this long for the supervisor's STOP before leaving")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--recorder-wait-s", opt.recorder_wait_s,
                 "lockstep: the longest wait for a recorder that does not move (it is held "
                 "within 1024 steps of the plant) before the run goes on without it")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--match-timeout-s", opt.match_timeout_s,
                 "wait this long for every drone and the supervisor after CONFIGURE")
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
  try {
    shoal::app::SetupLogging("plant", level);
  } catch (const std::exception& e) {
    std::cerr << "shoal-plant: " << e.what() << "\n";
    return 2;
  }
  opt.domain = domain;
  try {
    opt.security = shoal::app::LoadSecurity(security, "plant");
  } catch (const shoal::dds::SecurityError& e) {
    spdlog::critical("DDS Security: {}", e.what());
    return 2;
  }
  opt.liveliness_lease = static_cast<dds_duration_t>(lease_ms * 1e6);
  try {
    std::atomic<shoal::app::PlantNode*> node_ptr{nullptr};
    std::atomic<bool> interrupted{false};
    shoal::dds::SignalWatcher signals([&](int) {
      interrupted = true;
      if (auto* n = node_ptr.load()) n->Wake();
    });
    shoal::app::PlantNode node(opt);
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
