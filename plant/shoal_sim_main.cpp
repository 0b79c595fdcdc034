// SPDX-License-Identifier: Apache-2.0
// shoal-sim: runs a scenario in one process and writes the run folder.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/command_line.hpp"
#include "record/run_mcap.hpp"
#include "scenario/scenario.hpp"
#include "sim/harness.hpp"
#include "view/row_feed.hpp"
#include "view/view_model.hpp"

namespace {

// The in-process run has no run id (nothing to tell runs apart on a domain).
constexpr std::uint64_t kRunId = 0;

// run.mcap of an in-process run: no topics, so the view channels alone (the
// scene, frames, events and Foxglove's scene and transforms), fed from the
// harness's rows, and the run folder's files attached.
class SimRecord {
 public:
  SimRecord(const shoal::Scenario& s, const std::string& out_dir)
      : out_dir_(out_dir),
        file_(out_dir + "/run.mcap"),
        model_(s, kRunId),
        feed_(model_, kRunId, s.vehicles.size(),
              [this](const shoal::view::ViewMessage& m) { file_.WriteView(m); }) {
    file_.OnRun(kRunId, s, model_.SceneJson());
    feed_.Start();
  }

  void OnRow(const shoal::TelemetryRow& row) { feed_.OnRow(row); }

  void Finish(const shoal::Scenario& s, const nlohmann::json& summary) {
    feed_.Finish();
    file_.Finish({{"scenario.yaml", "application/yaml", s.source},
                  {"scene.json", "application/json", out_dir_ + "/scene.json"},
                  {"summary.json", "application/json", out_dir_ + "/summary.json"},
                  {"events.log", "text/plain", out_dir_ + "/events.log"}},
                 {{"run_id", shoal::view::RunIdText(kRunId)},
                  {"scenario", s.name},
                  {"result", summary.value("result", "")},
                  {"reason", summary.value("reason", "")}});
    if (!file_.error().empty())
      std::cerr << "shoal-sim: " << out_dir_ << "/run.mcap: " << file_.error() << std::endl;
  }

 private:
  std::string out_dir_;
  shoal::record::RunMcap file_;
  shoal::view::ViewModel model_;
  shoal::view::RowFeed feed_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"shoal-sim: the DANNC formation mission in one process (no DDS)"};
  std::string scenario_path, out_dir;
  bool no_mcap = false;
  app.add_option("scenario", scenario_path, "scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", out_dir,
                 "run folder to write (telemetry.csv, summary.json, run.mcap, ...)");
  app.add_flag("--no-mcap", no_mcap, "write no run.mcap (the view channels of the run)");
  // Runs while the flags are parsed, before the scenario is required (as --help does).
  app.add_flag_callback(
      "--schema-markdown",
      [] {
        std::cout << shoal::ScenarioReferenceMarkdown();
        throw CLI::Success();
      },
      "print every scenario key with its type, default, range and unit as Markdown "
      "(docs/scenario-reference.md) and exit");
  if (const auto code = shoal::cli::Parse(app, "shoal-sim", argc, argv)) return *code;
  try {
    const shoal::Scenario s = shoal::LoadScenario(scenario_path);
    shoal::HarnessOptions opt;
    opt.out_dir = out_dir;
    std::unique_ptr<SimRecord> record;
    if (!out_dir.empty() && !no_mcap) {
      std::filesystem::create_directories(out_dir);
      record = std::make_unique<SimRecord>(s, out_dir);
      opt.on_row = [&record](const shoal::TelemetryRow& row) { record->OnRow(row); };
    }
    const shoal::HarnessResult r = shoal::RunHarness(s, opt);
    if (record) record->Finish(s, r.summary);
    std::cout << r.summary.dump(2) << std::endl;
    return r.code;  // as shoal-supervisor: 0 ok, 3 failed
  } catch (const std::exception& e) {
    std::cerr << "shoal-sim: " << e.what() << std::endl;
    return 2;
  }
}
