// shoal-sim: runs a scenario in one process and writes the run folder.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>

#include "scenario/scenario.hpp"
#include "sim/harness.hpp"

int main(int argc, char** argv) {
  CLI::App app{"shoal-sim: the DANNC formation mission in one process (no DDS)"};
  std::string scenario_path, out_dir;
  app.add_option("scenario", scenario_path, "scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", out_dir, "run folder to write (telemetry.csv, summary.json, ...)");
  // Runs while the flags are parsed, before the scenario is required (as --help does).
  app.add_flag_callback(
      "--schema-markdown",
      [] {
        std::cout << shoal::ScenarioReferenceMarkdown();
        throw CLI::Success();
      },
      "print every scenario key with its type, default, range and unit as Markdown "
      "(docs/scenario-reference.md) and exit");
  CLI11_PARSE(app, argc, argv);
  try {
    const shoal::Scenario s = shoal::LoadScenario(scenario_path);
    shoal::HarnessOptions opt;
    opt.out_dir = out_dir;
    const shoal::HarnessResult r = shoal::RunHarness(s, opt);
    std::cout << r.summary.dump(2) << std::endl;
    return r.code;  // as shoal-supervisor: 0 ok, 3 failed
  } catch (const std::exception& e) {
    std::cerr << "shoal-sim: " << e.what() << std::endl;
    return 2;
  }
}
