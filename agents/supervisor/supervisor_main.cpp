// shoal-supervisor SCENARIO --out DIR: orchestrates and records one run.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <exception>
#include <iostream>

#include "app/process.hpp"
#include "app/security_options.hpp"
#include "dds/shoal_dds.hpp"
#include "scenario/scenario.hpp"
#include "supervisor_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "shoal-supervisor: loads and validates a scenario, waits for shoal-plant and one "
      "shoal-drone per vehicle, starts the run, records it and writes the run folder "
      "(telemetry.csv, events.log, summary.json, figures)."};
  shoal::app::SupervisorOptions opt;
  std::string level = "info", clock;
  int domain = 0;
  double lease_ms = 500.0;
  bool no_progress = false, list_topics = false, print_vehicles = false;
  app.add_option("scenario", opt.scenario_path, "scenario YAML file")->check(CLI::ExistingFile);
  app.add_option("--out", opt.out_dir, "run folder to write")->capture_default_str();
  app.add_option("--domain", domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--clock", clock, "override the scenario's clock: lockstep or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--rate", opt.rate_factor, "realtime: simulated seconds per wall-clock second")
      ->check(CLI::Range(0.01, 1000.0))
      ->capture_default_str();
  app.add_option("--ready-timeout-s", opt.ready_timeout_s,
                 "wait this long for the plant and every drone to be ready")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--stall-timeout-s", opt.stall_timeout_s,
                 "abort when the plant sends no ground truth for this long")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--plot", opt.plot_script,
                 "python script that draws the figures into the run folder");
  app.add_option("--log-level", level, "trace, debug, info, warn, error, critical, off")
      ->capture_default_str();
  app.add_option("--lease-ms", lease_ms,
                 "liveliness lease of every topic that has one (ms; the same on every process): a "
                 "peer silent this long is lost")
      ->check(CLI::Range(10.0, 60000.0))
      ->capture_default_str();
  app.add_flag("--no-progress", no_progress, "no progress line on stderr");
  app.add_flag("--attach", opt.attach,
               "record a run already in progress (its supervisor died): no CONFIGURE or START of "
               "a new run; the run id comes from the plant");
  app.add_flag("--list-topics", list_topics, "print the topic table and exit");
  app.add_flag(
      "--print-vehicles", print_vehicles,
      "validate the scenario, print its vehicle ids (one per line, leader first) and exit");
  shoal::app::SecurityOptions security;
  shoal::app::AddSecurityOptions(app, security);
  CLI11_PARSE(app, argc, argv);
  if (list_topics) {
    std::cout << shoal::dds::TopicTable();
    return 0;
  }
  if (print_vehicles) {
    if (opt.scenario_path.empty()) {
      std::cerr << "shoal-supervisor: --print-vehicles needs a scenario file\n";
      return 2;
    }
    try {
      const shoal::Scenario s = shoal::LoadScenario(opt.scenario_path);
      for (const auto& v : s.vehicles)
        if (v.leader) std::cout << v.id << "\n";
      for (const auto& v : s.vehicles)
        if (!v.leader) std::cout << v.id << "\n";
      return 0;
    } catch (const std::exception& e) {
      std::cerr << "shoal-supervisor: invalid scenario: " << e.what() << "\n";
      return 2;
    }
  }
  if (opt.scenario_path.empty() || opt.out_dir.empty()) {
    std::cerr << "shoal-supervisor: a scenario file and --out DIR are required (see --help)\n";
    return 2;
  }
  try {
    shoal::app::SetupLogging("supervisor", level);
  } catch (const std::exception& e) {
    std::cerr << "shoal-supervisor: " << e.what() << "\n";
    return 2;
  }
  opt.domain = domain;
  try {
    opt.security = shoal::app::LoadSecurity(security, "supervisor");
  } catch (const shoal::dds::SecurityError& e) {
    spdlog::critical("DDS Security: {}", e.what());
    return 2;
  }
  opt.liveliness_lease = static_cast<dds_duration_t>(lease_ms * 1e6);
  opt.progress = !no_progress;
  if (clock == "lockstep") opt.clock = shoal::ClockMode::kLockstep;
  if (clock == "realtime") opt.clock = shoal::ClockMode::kRealtime;
  try {
    std::atomic<shoal::app::SupervisorNode*> node_ptr{nullptr};
    std::atomic<bool> interrupted{false};
    shoal::dds::SignalWatcher signals([&](int) {
      interrupted = true;
      if (auto* n = node_ptr.load()) n->Wake();
    });
    shoal::app::SupervisorNode node(opt);
    node_ptr = &node;
    if (interrupted) node.Wake();
    const int rc = node.Run();
    node_ptr = nullptr;
    return rc;
  } catch (const shoal::ScenarioError& e) {
    std::cerr << "shoal-supervisor: invalid scenario: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}
