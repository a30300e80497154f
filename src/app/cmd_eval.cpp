// `axisbench eval` and `axisbench report`.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "axisbench/cue/cue_spec.hpp"
#include "axisbench/rollout/evaluate.hpp"
#include "axisbench/score/report.hpp"
#include "commands.hpp"

namespace axisbench::app {

void RegisterEval(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "evaluate a policy server over a sweep");
  auto o = std::make_shared<rollout::EvalOptions>();
  auto shard = std::make_shared<std::string>("0/1");
  auto task = std::make_shared<std::string>();
  auto sweep = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  cmd->add_option("--task", *task, "task file")->required();
  cmd->add_option("--sweep", *sweep, "sweep file (tasks/sweeps/*.json)")->required();
  cmd->add_option("--policy", o->policy_url, "policy server, ws://HOST:PORT")->required();
  cmd->add_flag("--privileged", o->privileged, "add privileged/* object poses (oracle servers)");
  cmd->add_option("--out", *out, "run directory (rerun to resume)")->required();
  cmd->add_option("--workers", o->workers, "worker processes")->check(CLI::PositiveNumber);
  cmd->add_option("--batch", o->batch,
                  "observations per policy request; above 1 each worker holds 2 x K episodes "
                  "and the server must advertise max_batch >= K")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--shard", *shard, "run the slice i/N of the sweep");
  cmd->add_option("--limit", o->limit, "run at most K of the missing episodes");
  cmd->add_option("--request-timeout", o->request_timeout_s, "seconds per policy request");
  cmd->add_option("--connect-timeout", o->connect_timeout_s, "seconds to reach the server");
  auto video = std::make_shared<std::string>("none");
  cmd->add_option("--video", *video, "MP4 rollouts: none | failures | all")
      ->check(CLI::IsMember({"none", "failures", "all"}));
  cmd->add_flag("--quiet", *quiet, "no progress line");
  auto cues = std::make_shared<std::string>();
  cmd->add_option("--cues", *cues,
                  "cues sent, NAME[,NAME...] (the sweep's and task's cues and the presets: " +
                      cue::BuiltinCueList() + "), each as observation/<image key>_<name>");
  cmd->callback([=] {
    if (!cues->empty()) o->cues = cue::SplitCueNames(*cues, "--cues");
    o->video = *video == "all"        ? rollout::EvalOptions::Video::kAll
               : *video == "failures" ? rollout::EvalOptions::Video::kFailures
                                      : rollout::EvalOptions::Video::kNone;
    o->task = *task;
    o->sweep = *sweep;
    o->out = *out;
    o->shard = rollout::ParseShard(*shard);
    o->progress = !*quiet;
    const rollout::EvalSummary s = rollout::RunEvaluation(
        *o, [&](const task::TaskSpec& t) { score::WriteReport({o->out}, o->out, &t); });
    std::printf("eval: %d episodes in shard, %d already done, %d run (%d errors); %d successes; "
                "report in %s/report.json\n",
                s.total, s.already_done, s.ran, s.errors, s.successes, out->c_str());
  });
}

void RegisterReport(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "merge runs or shards, rewrite report and heatmaps");
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto compare = std::make_shared<std::string>();
  auto pool = std::make_shared<bool>(false);
  auto label = std::make_shared<std::string>();
  cmd->add_option("dirs", *dirs, "run directories")->required();
  auto* out_opt = cmd->add_option("--out", *out, "output directory (default: the first run directory)");
  cmd->add_flag("--pool", *pool, "pool runs of one sweep (e.g. one per seed) into --out, not shards")
      ->needs(out_opt);
  cmd->add_option("--label", *label, "with --pool: the policy name the pooled report shows");
  cmd->add_option("--compare", *compare, "a run B: write B - A difference heatmaps");
  cmd->callback([=] {
    std::vector<std::filesystem::path> paths(dirs->begin(), dirs->end());
    const std::filesystem::path dest = out->empty() ? paths.front() : std::filesystem::path(*out);
    const auto report = *pool ? score::WritePooledReport(paths, dest, *label) : score::WriteReport(paths, dest);
    const auto& all = report["overall"];
    std::printf("report: %d episodes, success %.1f%% [%.1f, %.1f], %d errors -> %s\n",
                all["episodes"].get<int>(), 100 * all["success_rate"].get<double>(),
                100 * all["wilson95"][0].get<double>(), 100 * all["wilson95"][1].get<double>(),
                all["errors"].get<int>(), (dest / "report.json").c_str());
    if (!compare->empty()) {
      score::WriteComparison(paths.front(), *compare, dest);
      std::printf("compare: %s, %s\n", (dest / "compare.md").c_str(), (dest / "compare.html").c_str());
    }
  });
}

}  // namespace axisbench::app
