// `axisbench suite freeze` and `axisbench suite run` (scoring: cmd_suite_score.cpp).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "axisbench/rollout/episode.hpp"
#include "axisbench/suite/manifest.hpp"
#include "axisbench/suite/run.hpp"
#include "commands.hpp"

namespace axisbench::app {

void RegisterSuiteRunning(CLI::App& suite_cmd) {
  {
    auto* cmd = suite_cmd.add_subcommand("freeze", "write a suite file's manifest and fingerprints");
    auto file = std::make_shared<std::string>();
    cmd->add_option("--suite", *file, "suite file (suites/*.json)")->required();
    cmd->callback([=] {
      const suite::FrozenSuite s = suite::FreezeSuite(suite::LoadSuiteSpec(*file));
      std::printf("suite freeze: %s, %zu episodes -> %s; sha256 %s\n", s.spec.name.c_str(),
                  s.episodes.size(), s.spec.ManifestPath().c_str(), s.sha256.c_str());
    });
  }
  auto* cmd = suite_cmd.add_subcommand("run", "evaluate a policy server on a frozen suite");
  auto o = std::make_shared<suite::SuiteRunOptions>();
  auto file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto shard = std::make_shared<std::string>("0/1");
  auto axes = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  cmd->add_option("--suite", *file, "suite file (suites/*.json), frozen")->required();
  cmd->add_option("--policy", o->eval.policy_url,
                  "policy server, ws://HOST:PORT; or \"expert\": the scripted expert in process, "
                  "reading the simulator's state (the suite's ceiling)")
      ->required();
  cmd->add_option("--out", *out, "run directory (rerun to resume)")->required();
  cmd->add_option("--workers", o->eval.workers, "worker processes")->check(CLI::PositiveNumber);
  cmd->add_option("--batch", o->eval.batch, "observations per policy request (as for eval)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--shard", *shard, "run the slice i/N of the manifest (score the shards' "
                                     "directories together)");
  cmd->add_option("--axes", *axes, "only these axes, NAME[,NAME...] (the run is then incomplete)");
  cmd->add_option("--request-timeout", o->eval.request_timeout_s, "seconds per policy request");
  cmd->add_option("--connect-timeout", o->eval.connect_timeout_s, "seconds to reach the server");
  cmd->add_flag("--strict-fingerprints", o->strict_fingerprints,
                "stop when this machine's render or physics fingerprint differs from the "
                "suite's (default: run, marked unofficial)");
  cmd->add_flag("--quiet", *quiet, "no progress line");
  cmd->callback([=] {
    if (o->eval.policy_url == "expert") {
      o->eval.episode_policy = [](const sim::World& world, const task::TaskSpec& task, uint64_t seed) {
        return std::make_unique<rollout::ExpertPolicy>(task, world, seed);
      };
    }
    o->eval.out = *out;
    o->eval.shard = rollout::ParseShard(*shard);
    o->eval.progress = !*quiet;
    o->axes.clear();
    if (!axes->empty()) {
      std::string item;
      for (char c : *axes + ",") {
        if (c != ',') {
          item += c;
        } else if (!item.empty()) {
          o->axes.push_back(item);
          item.clear();
        }
      }
    }
    const suite::SuiteRunSummary s = suite::RunSuite(*file, *o);
    if (!s.official) {
      for (const auto& r : s.unofficial_reasons) std::printf("suite run: unofficial: %s\n", r.c_str());
    }
    std::printf("suite run: %d episodes in shard, %d already done, %d run (%d errors); %d "
                "successes%s; %s/suite_run.json\n",
                s.total, s.already_done, s.ran, s.errors, s.successes,
                s.official ? "" : "; UNOFFICIAL", out->c_str());
  });
}

}  // namespace axisbench::app
