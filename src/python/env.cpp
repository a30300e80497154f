#include "env.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/cue/cue_spec.hpp"
#include "axisbench/render/renderer.hpp"
#include "axisbench/suite/manifest.hpp"
#include "axisbench/suite/spec.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::python {
namespace {

namespace fs = std::filesystem;

// JSON text from the Python side (json.dumps), its parse errors as InputError.
core::Json ParseText(const std::string& text, const std::string& what) {
  try {
    return core::Json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(what + ": not valid JSON (NaN and infinities are not): " + e.what());
  }
}

// A task name is tasks/<name>.json; anything with a directory or a .json ending is a file.
fs::path TaskFile(const std::string& task) {
  if (task.empty()) throw InputError("task: a task name or file is required");
  const fs::path p(task);
  if (p.has_parent_path() || p.extension() == ".json") return core::ResolveResource(p);
  return core::ResolveResource(suite::SuiteTaskFile(task));
}

void Resize(task::CameraIntrinsicsSpec& spec, int width, int height) {
  if (width <= 0 && height <= 0) return;
  if (width <= 0 || height <= 0) {
    throw InputError("image size: width and height must both be positive, got " +
                     std::to_string(width) + " x " + std::to_string(height));
  }
  if (!spec.fov_deg) {  // explicit focal lengths: the same field of view on the new grid
    const core::Intrinsics k = rollout::IntrinsicsOf(spec).Resized(width, height);
    spec.fx = k.fx;
    spec.fy = k.fy;
    spec.cx = k.cx;
    spec.cy = k.cy;
  }
  spec.width = width;
  spec.height = height;
}

std::vector<cue::CueSpec> ReadCues(const std::vector<std::string>& entries,
                                   const task::TaskSpec& task) {
  std::vector<cue::CueSpec> out;
  for (size_t i = 0; i < entries.size(); ++i) {
    const std::string where = "cues[" + std::to_string(i) + "]";
    const core::Json j = ParseText(entries[i], where);
    if (j.is_string()) {
      out.push_back(cue::SelectCues({j.get<std::string>()}, task.cues).front());
    } else {
      out.push_back(cue::ParseCueSpec(core::JsonPath(j, "cues", where)));
    }
    for (size_t k = 0; k + 1 < out.size(); ++k) {
      if (out[k].name == out.back().name) {
        throw InputError(where + ": cue \"" + out.back().name + "\" named twice");
      }
    }
  }
  return out;
}

// {"objects": [{"name", "xy", "yaw"}], "articulated": [...]}: the things named take those
// places, the others their defaults.
task::InitialPlacement ReadPlacement(const core::JsonPath& j, const task::TaskSpec& task) {
  j.RequireKeys({"objects", "articulated"});
  task::InitialPlacement p = task::DefaultPlacement(task);
  for (const char* group : {"objects", "articulated"}) {
    if (!j.Has(group)) continue;
    const core::JsonPath list = j[group];
    const bool objects = std::string(group) == "objects";
    for (size_t i = 0; i < list.size(); ++i) {
      const core::JsonPath e = list[i];
      e.RequireKeys({"name", "xy", "yaw", "region"});
      const std::string name = e["name"].String();
      const int k = objects ? task.ObjectIndex(name) : task.ArticulatedIndex(name);
      if (k < 0) {
        throw InputError(e.path() + ".name: task " + task.name + " has no " +
                         (objects ? "object" : "articulated object") + " \"" + name + "\"");
      }
      task::Placement& place = objects ? p.objects[k] : p.articulated[k];
      place.xy = {e["xy"][0].Number(), e["xy"][1].Number()};
      place.yaw = e.NumberOr("yaw", place.yaw);
      place.region = -1;
    }
  }
  return p;
}

}  // namespace

SimEnv::SimEnv(const EnvConfig& config) : config_(config), task_(task::LoadTask(TaskFile(config.task))) {
  Resize(task_.cameras.front.intrinsics, config.width, config.height);
  Resize(task_.cameras.wrist.intrinsics, config.width, config.height);
  stages_ = task::LoadStages(task_);
  model_ = std::make_shared<const sim::WorldModel>(task::MakeWorldSpec(task_));
  rollout::ObservationConfig obs;
  obs.front = config.front;
  obs.wrist = config.wrist;
  obs.privileged = config.privileged;
  obs.cameras = config.cameras;
  if (config.cues) {
    obs.cue_list = ReadCues(*config.cues, task_);
    obs.cues = !obs.cue_list->empty();
  }
  if (config.observation_keys) {
    const std::vector<std::string> sent = rollout::ObservationKeys(task_, *model_, obs);
    for (const std::string& k : *config.observation_keys) {
      if (std::find(sent.begin(), sent.end(), k) != sent.end()) continue;
      std::string list;
      for (const std::string& s : sent) list += (list.empty() ? "" : ", ") + s;
      throw InputError("observation_keys: \"" + k + "\" is not a key of this environment's "
                       "observations; they carry: " + list);
    }
    obs.keys = config.observation_keys;
  }
  if (config.max_steps == 0 || config.max_steps < -1) {
    throw InputError("max_episode_steps: must be positive, got " + std::to_string(config.max_steps));
  }
  max_steps_ = config.max_steps > 0 ? config.max_steps : task_.max_steps;
  observer_ = std::make_unique<rollout::Observer>(task_, model_->VisualModel(), obs);
}

SimEnv::~SimEnv() = default;

const rollout::ObservationConfig& SimEnv::observation_config() const { return observer_->config(); }

std::vector<std::string> SimEnv::ObservationKeys() const {
  std::vector<std::string> keys = rollout::ObservationKeys(task_, *model_, observer_->config());
  const auto& only = observer_->config().keys;
  if (!only) return keys;
  std::vector<std::string> out;
  for (const auto& k : keys) {
    if (std::find(only->begin(), only->end(), k) != only->end()) out.push_back(k);
  }
  return out;
}

policy::Map SimEnv::Reset(uint64_t seed, const std::string& options_json) {
  const core::Json options = ParseText(options_json, "reset options");
  const core::JsonPath o(options, "reset options");
  o.RequireKeys({"index", "episode", "placement", "azimuth_offset_deg", "calibration"});
  if (o.Has("episode") && (o.Has("placement") || o.Has("index") || o.Has("calibration") ||
                           o.Has("azimuth_offset_deg"))) {
    throw InputError("reset options: \"episode\" (a manifest line) sets the placement, camera "
                     "and calibration; give it alone");
  }
  rollout::EpisodeSetup setup;
  int64_t episode_id = 0;  // the observation's episode key: the index (0 for a manifest line)
  episode_max_steps_ = max_steps_;
  if (o.Has("episode")) {
    const suite::SuiteEpisode e = suite::ParseManifestLine(options.at("episode"), "reset options: episode");
    if (e.task != task_.name) {
      throw InputError("reset options: episode " + e.id + " is of task " + e.task +
                       ", this environment's is " + task_.name);
    }
    setup = e.setup;
    if (config_.max_steps < 0) episode_max_steps_ = e.max_steps;
  } else {
    // The placement `axisbench demo --seed SEED` records as episode `index`, its expert seed.
    const int index = o.IntOr("index", 0);
    if (index < 0) throw InputError("reset options: index must be 0 or more");
    episode_id = index;
    core::Rng rng = core::Rng::ForEpisode(seed, static_cast<uint64_t>(index));
    setup.placement = task::SampleInitialPlacement(task_, rng);
    setup.seed = rng.NextU64();
    if (o.Has("placement")) setup.placement = ReadPlacement(o["placement"], task_);
    setup.azimuth_offset_deg = o.NumberOr("azimuth_offset_deg", 0.0);
    if (!(std::abs(setup.azimuth_offset_deg) <= 180.0)) {
      throw InputError("reset options: azimuth_offset_deg must be in [-180, 180]");
    }
    if (o.Has("calibration")) {
      setup.camera_errors =
          rollout::Observer::DrawCameraErrors(suite::ReadPerturbation(o["calibration"]), setup.seed);
    }
  }
  sim::Placement placement = task::SimPlacement(task_, setup.placement);
  episode_.reset();
  if (world_) {
    world_->Reset(std::move(placement));
  } else {
    world_ = std::make_unique<sim::World>(model_, std::move(placement));
  }
  observer_->SetEpisode(setup.azimuth_offset_deg, setup.camera_errors);
  rollout::EpisodeOptions eo;
  eo.max_steps = episode_max_steps_;
  eo.replan_steps = 0;
  eo.stop_at_success = config_.stop_at_success;
  eo.stages = &stages_;
  eo.episode_id = episode_id_ = episode_id;
  final_observed_ = false;
  episode_.emplace(*world_, *observer_, task_, eo);
  episode_->Advance();
  if (episode_->ended()) {  // a zero-step episode: nothing to ask
    Observe();
    return FinalObservation();
  }
  return episode_->TakeObservation();
}

void SimEnv::Observe() {
  if (final_observed_) return;
  observer_->Observe(*world_, true);
  final_observed_ = true;
}

policy::Map SimEnv::FinalObservation() const {
  policy::Map obs = observer_->ToPolicyObservation(observer_->frame(), *world_);
  const auto& c = observer_->config();
  if (observer_->Sends(c.step_key)) obs[c.step_key] = episode_->stats().steps;
  if (observer_->Sends(c.episode_key)) obs[c.episode_key] = episode_id_;
  return obs;
}

StepResult SimEnv::Step(const policy::Action& action) {
  if (!episode_) throw InputError("step: call reset() first");
  if (episode_->ended()) {
    throw InputError("step: the episode has ended (" +
                     std::string(episode_->stats().success ? "terminated: success" : "truncated") +
                     " after " + std::to_string(episode_->stats().steps) +
                     " steps); call reset() to start another");
  }
  for (int k = 0; k < policy::kActionDim; ++k) {
    if (!std::isfinite(action[k])) {
      throw InputError("step: action[" + std::to_string(k) + "] is " +
                       (std::isnan(action[k]) ? "NaN" : "infinite"));
    }
  }
  const bool was_success = episode_->stats().success;
  policy::ActionChunk chunk;
  chunk.actions.push_back(action);
  episode_->Deliver(chunk, 0.0);
  episode_->Advance();
  StepResult r;
  const rollout::EpisodeStats& s = episode_->stats();
  r.reward = s.success && !was_success ? 1.0 : 0.0;
  if (episode_->ended()) {
    if (!s.error.empty()) throw Error("step: the episode ended in an error: " + s.error);
    r.terminated = s.success && config_.stop_at_success;
    r.truncated = !r.terminated;
    Observe();
    r.observation = FinalObservation();
  } else {
    r.observation = episode_->TakeObservation();
  }
  return r;
}

const rollout::EpisodeStats& SimEnv::stats() const {
  if (!episode_) throw InputError("call reset() first");
  return episode_->stats();
}

int SimEnv::furthest_stage() const { return episode_ ? episode_->furthest_stage() : -1; }

std::vector<double> SimEnv::State() const {
  if (!world_) throw InputError("state: call reset() first");
  return world_->GetState();
}

SimEnv::CueView SimEnv::CueInputsOf(const std::string& view) const {
  if (!episode_) throw InputError("cue_inputs: call reset() first");
  if (view != "front" && view != "wrist") {
    throw InputError("cue_inputs: view must be \"front\" or \"wrist\", got \"" + view + "\"");
  }
  const rollout::Frame& f = observer_->frame();
  const rollout::View& v = view == "front" ? f.front : f.wrist;
  CueView out;
  out.camera = v.cue_camera;
  out.X_W_tcp = world_->TcpPose();
  out.gripper_opening = f.gripper_opening;
  out.rgb = v.rgb;
  out.depth = v.depth;
  out.tcp_history = observer_->tcp_history();
  return out;
}

core::Image SimEnv::RenderFront() {
  if (!world_) throw InputError("render: call reset() first");
  return observer_->RenderWithDepth(*world_, observer_->FrontCamera()).rgb;
}

}  // namespace axisbench::python
