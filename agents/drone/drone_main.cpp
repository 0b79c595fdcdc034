// SPDX-License-Identifier: Apache-2.0
// shoal-drone --id N: one drone's on-board computer.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <exception>
#include <iostream>

#include "app/node_main.hpp"
#include "cli/command_line.hpp"
#include "dds/shoal_dds.hpp"
#include "drone_node.hpp"

namespace {

/// The drone's own flags.
void AddDroneOptions(CLI::App& app, shoal::app::DroneOptions& opt) {
  app.add_option("--match-timeout-s", opt.match_timeout_s,
                 "wait this long for the plant and the supervisor after CONFIGURE")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--idle-timeout-s", opt.idle_timeout_s,
                 "while running, give up (FAILSAFE, exit 1) after this long without a measurement")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "shoal-drone: one drone's on-board computer. Runs the DANNC controller on its own "
      "Measurement (DDS partition drone/<id>) and publishes its ThrustCommand, AcousticOut, "
      "DroneTelemetry and DroneStatus. Configured and started by shoal-supervisor."};
  shoal::app::DroneOptions opt;
  shoal::app::CommonOptions common;
  app.add_option("--id", opt.id, "drone id (as in the scenario)")->check(CLI::Range(1, 1000000));
  shoal::app::AddCommonOptions(app, common);
  AddDroneOptions(app, opt);
  if (const auto code = shoal::cli::Parse(app, "shoal-drone", argc, argv)) return *code;
  if (common.list_topics) {
    std::cout << shoal::dds::TopicTable();
    return 0;
  }
  if (opt.id <= 0) {
    std::cerr << "shoal-drone: --id is required (a positive drone id)\n";
    return 2;
  }
  const std::string name = std::to_string(opt.id);
  const auto start = shoal::app::Start("shoal-drone", "drone " + name, "drone-" + name, common);
  if (!start) return 2;
  opt.domain = start->domain;
  opt.liveliness_lease = start->liveliness_lease;
  opt.security = start->security;
  return shoal::app::RunNode<shoal::app::DroneNode>("shoal-drone", opt);
}
