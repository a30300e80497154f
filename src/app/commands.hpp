#pragma once
// Each subcommand registers itself on the CLI11 app; the work is done by library functions.

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace axisbench::app {

void RegisterInfo(CLI::App& app);
void RegisterRender(CLI::App& app);
void RegisterEval(CLI::App& app);
void RegisterReport(CLI::App& app);
void RegisterPage(CLI::App& app);
void RegisterDemo(CLI::App& app);
void RegisterReplay(CLI::App& app);
void RegisterCues(CLI::App& app);
// `suite` is a group: freeze and run (cmd_suite.cpp), score and compare (cmd_suite_score.cpp).
void RegisterSuiteRunning(CLI::App& suite_cmd);
void RegisterSuiteScoring(CLI::App& suite_cmd);
void RegisterLeaderboard(CLI::App& app);
void RegisterBenchDemo(CLI::App& bench);
// `bench` is a group; each benchmark adds itself under it.
void RegisterBenchPhysics(CLI::App& bench);
void RegisterBenchRender(CLI::App& bench);
void RegisterBenchPolicy(CLI::App& bench);
void RegisterBenchBatch(CLI::App& bench);
void RegisterBenchStages(CLI::App& bench);

// "a,b,c" as numbers; throws InputError naming `option` and the bad item.
std::vector<double> ParseNumberList(const std::string& text, const std::string& option);

}  // namespace axisbench::app
