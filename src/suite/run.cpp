#include "axisbench/suite/run.hpp"

#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/rollout/provenance.hpp"
#include "axisbench/score/scorecard.hpp"
#include "axisbench/suite/fingerprint.hpp"
#include "axisbench/suite/manifest.hpp"

namespace axisbench::suite {

using rollout::EpisodePlan;
using rollout::EvalOptions;
using rollout::PlanOutcome;

namespace fs = std::filesystem;
using core::Json;

SuiteRunSummary RunSuite(const fs::path& suite_file, const SuiteRunOptions& options) {
  const EvalOptions& o = options.eval;
  rollout::ValidateOptions(o);
  const FrozenSuite suite = LoadFrozenSuite(suite_file);
  std::set<std::string> axes(options.axes.begin(), options.axes.end());
  for (const auto& a : axes) {
    bool known = false;
    for (const auto& s : suite.spec.axes) known = known || s.name == a;
    if (!known) throw InputError("--axes: " + suite.spec.name + " has no axis \"" + a + "\"");
  }

  SuiteRunSummary summary;
  const std::set<int> finished = rollout::FinishedEpisodes(o.out);
  std::vector<std::string> task_order;
  std::map<std::string, std::vector<int>> todo;
  Json counts = Json::object();
  for (const auto& e : suite.episodes) {
    Json& n = counts[e.axis][e.task];
    n = n.is_null() ? 1 : n.get<int>() + 1;
    if ((!axes.empty() && !axes.count(e.axis)) || !o.shard.Contains(e.index)) continue;
    ++summary.total;
    if (finished.count(e.index)) {
      ++summary.already_done;
      continue;
    }
    if (!todo.count(e.task)) task_order.push_back(e.task);
    todo[e.task].push_back(e.index);
  }

  // Tasks and their stage lists, before anything runs: a bad stage file is an input error.
  std::map<std::string, task::TaskSpec> tasks;
  std::map<std::string, task::StageList> stages;
  for (const auto& e : suite.episodes) {
    if (tasks.count(e.task)) continue;
    const auto& t = tasks.emplace(e.task, task::LoadTask(core::ResolveResource(e.task_file))).first->second;
    stages.emplace(e.task, task::LoadStages(t));
  }
  // Each task's observation, narrowed to the keys the server says its policy reads: a key that
  // some task of the run cannot send is refused before anything runs.
  std::map<std::string, rollout::ObservationConfig> observations;
  const auto keys = todo.empty() ? std::nullopt : rollout::ProbePolicyServer(o);
  for (const auto& name : task_order) {
    const task::TaskSpec& t = tasks.at(name);
    observations.emplace(name, rollout::NarrowObservation(ProtocolObservation(suite.spec.protocol, t),
                                                          t, keys, o.policy_url,
                                                          "suite task " + name));
  }
  // Before the first episode: does this machine render and simulate as the suite's did?
  const MachineCheck machine = CheckMachine(suite, options.renderer);
  const FingerprintCheck& fp = machine.fingerprints;
  if (!fp.mismatches.empty()) {
    if (options.strict_fingerprints) {
      throw InputError(fp.mismatches.front() + (fp.mismatches.size() > 1
                                                     ? " (and " + std::to_string(fp.mismatches.size() - 1) + " more)"
                                                     : "") +
                       "; --strict-fingerprints: not run");
    }
    summary.official = false;
    summary.unofficial_reasons = fp.mismatches;
  }
  // A card from a modified harness is not ranked: changes under results/ alone do not count.
  const core::SourceTree tree = core::DescribeSourceTree();
  if (!tree.clean) {
    std::string what = "harness tree modified (";
    for (size_t k = 0; k < tree.modified.size(); ++k) what += (k ? ", " : "") + tree.modified[k];
    summary.official = false;
    summary.unofficial_reasons.push_back(
        tree.commit == "unknown" ? "harness commit unknown (not a git checkout)" : what + ")");
  }
  const rollout::RunLock lock(o.out);
  const std::set<int> done = rollout::PrepareResume(o.out);

  // The policy's metadata (the first worker records it) and the renderer's description.
  Json provenance = rollout::DescribeRunHost();
  provenance["renderer"] = machine.renderer;
  provenance["commit"] = core::SourceCommit();
  provenance["harness_tree"] = {{"commit", tree.commit}, {"clean", tree.clean},
                                {"modified", tree.modified}};
  Json stage_records = Json::object();
  for (const auto& [name, list] : stages) stage_records[name] = rollout::StagesRecord(list);
  const Json spec_json = core::ReadJsonFile(suite_file);
  Json run = {{"suite", {{"name", suite.spec.name}, {"sha256", suite.sha256}, {"file", core::PortablePath(suite_file)}}},
              {"counts", counts},
              {"axes_run", axes.empty() ? Json(nullptr) : Json(options.axes)},
              {"shard", std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count)},
              {"official", summary.official},
              {"unofficial_reasons", summary.unofficial_reasons},
              {"fingerprints", fp.details},
              {"policy", {{"url", o.in_process_policy || o.episode_policy ? "in-process" : o.policy_url}}},
              {"provenance", provenance},
              {"constants", spec_json.at("protocol")},
              {"aggregation", suite.spec.aggregation},
              {"stages", stage_records},
              {"workers", o.workers},
              {"batch", o.batch}};
  core::WriteJsonFile(o.out / "suite_run.json", run);

  PlanOutcome outcome;
  for (const auto& name : task_order) {
    const task::TaskSpec& t = tasks.at(name);
    std::map<int, const SuiteEpisode*> by_index;
    for (int i : todo.at(name)) by_index[i] = &suite.episodes[i];
    EpisodePlan plan;
    plan.task = &t;
    plan.label = "suite " + name;
    plan.observation = observations.at(name);
    const SuiteEpisode& first = *by_index.begin()->second;
    plan.max_steps = first.max_steps;
    plan.replan_steps = first.replan_steps;
    plan.stages = &stages.at(name);
    plan.setup = [&suite](int index) { return suite.episodes[index].setup; };
    plan.describe = [&suite](int index) {
      const SuiteEpisode& e = suite.episodes[index];
      return Json{{"index", e.index}, {"id", e.id}, {"axis", e.axis}, {"task", e.task},
                  {"seed", e.seed}};
    };
    for (const auto& [i, e] : by_index) {
      if (e->max_steps != plan.max_steps || e->replan_steps != plan.replan_steps) {
        throw InputError(e->id + ": max_steps and replan_steps must be the same for every "
                         "episode of a task");
      }
    }
    outcome = rollout::RunPlan(o, plan, todo.at(name), 0, static_cast<int>(todo.at(name).size()));
    if (outcome.stopped) break;
  }
  if (fs::exists(o.out / "policy_metadata.json")) {  // what the first worker to connect saw
    run["policy"]["metadata"] = core::ReadJsonFile(o.out / "policy_metadata.json");
    core::WriteJsonFile(o.out / "suite_run.json", run);
  }
  for (const auto& rec : rollout::ReadEpisodes(o.out)) {
    summary.successes += rec["success"].get<bool>();
    if (!done.count(rec["index"].get<int>())) {
      ++summary.ran;
      summary.errors += !rec["error"].is_null();
    }
  }
  if (fs::exists(o.out / "episodes.jsonl")) score::WriteScorecard({o.out}, std::nullopt);
  if (outcome.stopped) {
    throw Error("suite run stopped early: " + outcome.reason + "; " +
                std::to_string(summary.ran) + " episodes recorded; rerun with the same --out to finish");
  }
  return summary;
}

}  // namespace axisbench::suite
