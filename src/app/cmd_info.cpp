#include <CLI/CLI.hpp>
#include "commands.hpp"
namespace axisbench::app {
void RegisterInfo(CLI::App& app) { app.add_subcommand("info", "robot and harness info"); }
void RegisterBenchPhysics(CLI::App& bench) { bench.add_subcommand("physics", "physics"); }
}
