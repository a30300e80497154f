// The axisbench command: argument handling only. Exit codes: 0 success, 1 runtime failure,
// 2 bad usage or bad input.
#include <CLI/CLI.hpp>
#include <iostream>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"axisbench: closed-loop evaluation of visuomotor robot policies"};
  app.set_version_flag("--version", axisbench::core::Version());
  app.require_subcommand(1);
  axisbench::app::RegisterInfo(app);
  axisbench::app::RegisterRender(app);
  axisbench::app::RegisterEval(app);
  axisbench::app::RegisterReport(app);
  axisbench::app::RegisterPage(app);
  axisbench::app::RegisterDemo(app);
  axisbench::app::RegisterReplay(app);
  axisbench::app::RegisterCues(app);
  CLI::App* suite = app.add_subcommand("suite", "the frozen AxisBench suite: freeze, run, score, compare");
  suite->require_subcommand(1);
  axisbench::app::RegisterSuiteRunning(*suite);
  axisbench::app::RegisterSuiteScoring(*suite);
  axisbench::app::RegisterLeaderboard(app);
  CLI::App* bench = app.add_subcommand("bench", "measure one stage on this machine");
  bench->require_subcommand(1);
  axisbench::app::RegisterBenchPhysics(*bench);
  axisbench::app::RegisterBenchRender(*bench);
  axisbench::app::RegisterBenchPolicy(*bench);
  axisbench::app::RegisterBenchBatch(*bench);
  axisbench::app::RegisterBenchDemo(*bench);
  axisbench::app::RegisterBenchStages(*bench);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "axisbench: " << e.what() << " (see --help)\n";
    return 2;
  } catch (const axisbench::InputError& e) {
    std::cerr << "axisbench: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "axisbench: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
