// SPDX-License-Identifier: Apache-2.0
// shoal-supervisor SCENARIO --out DIR: orchestrates and records one run.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "app/node_main.hpp"
#include "cli/command_line.hpp"
#include "dds/shoal_dds.hpp"
#include "scenario/scenario.hpp"
#include "supervisor_node.hpp"

namespace {

/// The supervisor's own run flags (--clock into `clock`).
void AddSupervisorOptions(CLI::App& app, shoal::app::SupervisorOptions& opt, std::string& clock) {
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
}

/// --print-vehicles: the scenario's vehicle ids, leader first; 2 when invalid.
int PrintVehicles(const std::string& scenario_path) {
  if (scenario_path.empty()) {
    std::cerr << "shoal-supervisor: --print-vehicles needs a scenario file\n";
    return 2;
  }
  try {
    const shoal::Scenario s = shoal::LoadScenario(scenario_path);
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "shoal-supervisor: loads and validates a scenario, waits for shoal-plant and one "
      "shoal-drone per vehicle, starts the run, records it and writes the run folder "
      "(telemetry.csv, events.log, summary.json, figures)."};
  shoal::app::SupervisorOptions opt;
  shoal::app::CommonOptions common;
  std::string clock;
  bool no_progress = false, print_vehicles = false;
  app.add_option("scenario", opt.scenario_path, "scenario YAML file")->check(CLI::ExistingFile);
  app.add_option("--out", opt.out_dir, "run folder to write")->capture_default_str();
  shoal::app::AddCommonOptions(app, common);
  AddSupervisorOptions(app, opt, clock);
  app.add_flag("--no-progress", no_progress, "no progress line on stderr");
  bool no_mcap = false;
  app.add_flag("--no-mcap", no_mcap,
               "do not record run.mcap (every topic, for Foxglove and replay)");
  app.add_flag("--attach", opt.attach,
               "record a run already in progress (its supervisor died): no CONFIGURE or START of "
               "a new run; the run id comes from the plant");
  app.add_flag(
      "--print-vehicles", print_vehicles,
      "validate the scenario, print its vehicle ids (one per line, leader first) and exit");
  if (const auto code = shoal::cli::Parse(app, "shoal-supervisor", argc, argv)) return *code;
  if (common.list_topics) {
    std::cout << shoal::dds::TopicTable();
    return 0;
  }
  if (print_vehicles) return PrintVehicles(opt.scenario_path);
  if (opt.scenario_path.empty() || opt.out_dir.empty()) {
    std::cerr << "shoal-supervisor: a scenario file and --out DIR are required (see --help)\n";
    return 2;
  }
  const auto start = shoal::app::Start("shoal-supervisor", "supervisor", "supervisor", common);
  if (!start) return 2;
  opt.domain = start->domain;
  opt.liveliness_lease = start->liveliness_lease;
  opt.security = start->security;
  opt.progress = !no_progress;
  opt.record_mcap = !no_mcap;
  if (clock == "lockstep") opt.clock = shoal::ClockMode::kLockstep;
  if (clock == "realtime") opt.clock = shoal::ClockMode::kRealtime;
  return shoal::app::RunNode<shoal::app::SupervisorNode>("shoal-supervisor", opt);
}
