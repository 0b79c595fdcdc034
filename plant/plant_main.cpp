// SPDX-License-Identifier: Apache-2.0
// shoal-plant: the simulated world behind DDS.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "app/node_main.hpp"
#include "cli/command_line.hpp"
#include "dds/shoal_dds.hpp"
#include "plant_node.hpp"

namespace {

/// The plant's own flags.
void AddPlantOptions(CLI::App& app, shoal::app::PlantOptions& opt) {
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
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "shoal-plant: integrates every vehicle's dynamics, injects the disturbances, produces "
      "each drone's Measurement and carries the acoustic channel. Configured and started by "
      "shoal-supervisor."};
  shoal::app::PlantOptions opt;
  shoal::app::CommonOptions common;
  shoal::app::AddCommonOptions(app, common);
  AddPlantOptions(app, opt);
  if (const auto code = shoal::cli::Parse(app, "shoal-plant", argc, argv)) return *code;
  if (common.list_topics) {
    std::cout << shoal::dds::TopicTable();
    return 0;
  }
  const auto start = shoal::app::Start("shoal-plant", "plant", "plant", common);
  if (!start) return 2;
  opt.domain = start->domain;
  opt.liveliness_lease = start->liveliness_lease;
  opt.security = start->security;
  return shoal::app::RunNode<shoal::app::PlantNode>("shoal-plant", opt);
}
