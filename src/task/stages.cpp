#include "axisbench/task/stages.hpp"

#include <nlohmann/json.hpp>
#include <set>

#include "axisbench/core/error.hpp"

namespace axisbench::task {
namespace {

constexpr const char* kSuccess = "success";

}  // namespace

std::vector<std::string> StageList::Names() const {
  std::vector<std::string> names;
  for (const auto& s : stages) names.push_back(s.name);
  return names;
}

std::filesystem::path StageFilePath(const TaskSpec& task) {
  if (task.source.empty()) return {};
  return task.source.parent_path() / "stages" / (task.source.stem().string() + ".json");
}

StageList ReadStages(const std::filesystem::path& file, const TaskSpec& task) {
  const core::Json doc = core::ReadJsonFile(file);
  const core::JsonPath root(doc, file.string());
  if (!doc.is_object()) root.Fail("expected an object with `stages`");
  root.RequireKeys({"stages"});
  const core::JsonPath list = root["stages"];
  if (!list.value().is_array()) list.Fail("expected an array of stages");
  if (list.size() == 0) list.Fail("the stage list is empty; its last stage must be \"success\"");
  StageList out;
  out.source = file;
  std::set<std::string> names;
  for (size_t k = 0; k < list.size(); ++k) {
    const core::JsonPath entry = list[k];
    if (!entry.value().is_object()) entry.Fail("expected {\"name\": ..., \"predicate\": ...}");
    entry.RequireKeys({"name", "predicate"});
    Stage stage;
    stage.name = entry["name"].String();
    if (stage.name.empty()) entry["name"].Fail("must not be empty");
    if (!names.insert(stage.name).second) entry["name"].Fail("stage '" + stage.name + "' twice");
    // Errors below name the stage by index and name.
    const core::JsonPath at(entry.value(), file.string(),
                            list.path() + "[" + std::to_string(k) + "] (\"" + stage.name + "\")");
    const core::JsonPath pred = at["predicate"];
    const bool last = k + 1 == list.size();
    if (pred.value().is_string()) {
      if (pred.String() != kSuccess) {
        pred.Fail("expected a predicate object or \"success\", got \"" + pred.String() + "\"");
      }
      if (!last) pred.Fail("\"success\" must be the last stage");
      stage.is_success = true;
    } else {
      if (last) {
        pred.Fail("the last stage must be the task's success (\"predicate\": \"success\")");
      }
      if (pred.value().is_object() && pred.Has("hold_steps")) {
        pred["hold_steps"].Fail("a stage takes no hold_steps: it holds at its first step");
      }
      stage.predicate = ReadSuccess(pred, task, /*nested=*/true);
    }
    out.stages.push_back(std::move(stage));
  }
  return out;
}

StageList LoadStages(const TaskSpec& task) {
  const auto file = StageFilePath(task);
  if (!file.empty() && std::filesystem::exists(file)) return ReadStages(file, task);
  StageList out;
  Stage s;
  s.name = kSuccess;
  s.is_success = true;
  out.stages.push_back(std::move(s));
  return out;
}

StageTracker::StageTracker(const TaskSpec& task, const StageList& stages)
    : task_(&task), stages_(&stages) {
  AXB_CHECK(!stages.stages.empty() && stages.stages.back().is_success,
            "a stage list ends with the task's success");
  outcomes_.assign(stages.stages.size(), {});
  armed_.assign(stages.stages.size(), true);
}

void StageTracker::Begin(const sim::World& world) {
  steps_ = 0;
  for (size_t k = 0; k < outcomes_.size(); ++k) {
    const Stage& s = stages_->stages[k];
    const bool holds = s.is_success ? Success(*task_, world) : Success(s.predicate, world);
    outcomes_[k] = StageOutcome{-1, holds, holds};
    armed_[k] = !holds;
  }
}

void StageTracker::Update(const sim::World& world, const SuccessTracker& success) {
  const int t = steps_++;
  for (size_t k = 0; k < outcomes_.size(); ++k) {
    StageOutcome& o = outcomes_[k];
    const Stage& s = stages_->stages[k];
    if (s.is_success) {
      o.first_step = success.success_step();
      continue;
    }
    if (o.first_step >= 0) continue;
    const bool holds = Success(s.predicate, world);
    if (!holds) {
      armed_[k] = true;
      continue;
    }
    const bool after_previous =
        k == 0 || outcomes_[k - 1].first_step >= 0 || outcomes_[k - 1].at_reset;
    if (armed_[k] && after_previous) o.first_step = t;
  }
}

void StageTracker::Finish(const sim::World& world, const SuccessTracker& success) {
  for (size_t k = 0; k < outcomes_.size(); ++k) {
    const Stage& s = stages_->stages[k];
    outcomes_[k].at_end = s.is_success ? success.consecutive() > 0 : Success(s.predicate, world);
  }
}

int StageTracker::furthest() const {
  for (int k = static_cast<int>(outcomes_.size()) - 1; k >= 0; --k) {
    if (outcomes_[k].first_step >= 0) return k;
  }
  return -1;
}

core::Json StageTracker::ToJson() const {
  core::Json stages = core::Json::array();
  for (size_t k = 0; k < outcomes_.size(); ++k) {
    const StageOutcome& o = outcomes_[k];
    stages.push_back(
        {{"name", stages_->stages[k].name},
         {"first_step", o.first_step >= 0 ? core::Json(o.first_step) : core::Json(nullptr)},
         {"at_reset", o.at_reset},
         {"at_end", o.at_end}});
  }
  const int f = furthest();
  return {{"stages", stages},
          {"furthest_stage", f >= 0 ? core::Json(stages_->stages[f].name) : core::Json(nullptr)},
          {"furthest_stage_index", f}};
}

}  // namespace axisbench::task
