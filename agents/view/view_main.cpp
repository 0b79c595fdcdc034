// SPDX-License-Identifier: Apache-2.0
// shoal-view [--listen ADDR:PORT] [--replay run.mcap]: watch a run live, or
// replay a recorded one, in a browser (the built-in page) or in Foxglove
// (its WebSocket protocol), on one port.
#include <CLI/CLI.hpp>
#include <iostream>

#include "app/node_main.hpp"
#include "cli/command_line.hpp"
#include "listen_address.hpp"
#include "view_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "shoal-view: the swarm live (a read-only observer of the domain) or a recorded run.mcap, "
      "served as a web page and over the Foxglove WebSocket protocol"};
  shoal::app::CommonOptions common;
  shoal::app::AddCommonOptions(app, common);
  shoal::view::ViewOptions opt;
  std::string listen = "127.0.0.1:8765";
  app.add_option("--listen", listen, "address and port to serve on (port 0: any free port)")
      ->capture_default_str();
  app.add_option("--replay", opt.replay, "play this run.mcap instead of watching the domain")
      ->check(CLI::ExistingFile);
  app.add_option("--speed", opt.speed, "replay: run seconds per wall second")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--exit-at-end", opt.exit_at_end, "replay: exit once the file is played");
  app.add_option("--every-steps", opt.every_steps, "live: a view frame every N control steps")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  if (const auto code = shoal::cli::Parse(app, "shoal-view", argc, argv)) return *code;
  if (common.list_topics) {
    std::cout << shoal::dds::TopicTable();
    return 0;
  }
  try {
    const shoal::view::ListenAddress a = shoal::view::ParseListen(listen);
    opt.address = a.address;
    opt.port = a.port;
  } catch (const std::exception& e) {
    std::cerr << "shoal-view: --listen: " << e.what() << "\n";
    return 2;
  }
  const auto start = shoal::app::Start("shoal-view", "view", "view", common);
  if (!start) return 2;
  opt.domain = start->domain;
  opt.liveliness_lease = start->liveliness_lease;
  opt.security = start->security;
  return shoal::app::RunNode<shoal::view::ViewNode>("shoal-view", opt);
}
