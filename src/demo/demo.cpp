#include "axisbench/demo/demo.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/io/demo_file.hpp"
#include "axisbench/rollout/episode.hpp"
#include "axisbench/rollout/workers.hpp"
#include "axisbench/score/report.hpp"
#include "axisbench/task/placement.hpp"
#include "axisbench/task/success.hpp"

namespace axisbench::demo {

using rollout::EpisodeOptions;
using rollout::EpisodeStats;
using rollout::ExpertPolicy;
using rollout::Frame;
using rollout::ObservationConfig;
using rollout::Observer;
using rollout::ProgressLine;
using rollout::RunEpisode;
using rollout::RunWorkers;

namespace {

namespace fs = std::filesystem;

void AppendImage(io::ImageSequence& seq, const core::Image& img) {
  seq.height = img.height;
  seq.width = img.width;
  seq.rgb.insert(seq.rgb.end(), img.data.begin(), img.data.end());
}

void AppendArray(io::ArraySequence& seq, std::vector<int> shape, const double* v, int n) {
  seq.frame_shape = std::move(shape);
  seq.values.insert(seq.values.end(), v, v + n);
}

void AppendMatrix(io::ArraySequence& seq, const Eigen::MatrixXd& m) {
  // Row-major, as numpy reads it.
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> r = m;
  AppendArray(seq, {static_cast<int>(m.rows()), static_cast<int>(m.cols())}, r.data(),
              static_cast<int>(r.size()));
}

void AppendFloat32(io::Float32Sequence& seq, std::vector<int> shape, const std::vector<float>& v) {
  seq.frame_shape = std::move(shape);
  seq.values.insert(seq.values.end(), v.begin(), v.end());
}

// Appends each cue of the frame's two views: obs/<view>_<name>.
void RecordCues(io::DemoRecord& demo, const Frame& f, const std::vector<cue::CueSpec>& cues) {
  for (const auto& [view, name] : {std::pair{&f.front, kFrontDatasetView},
                                   std::pair{&f.wrist, kWristDatasetView}}) {
    for (size_t i = 0; i < cues.size(); ++i) {
      const std::string key = std::string(name) + "_" + cues[i].name;
      if (cues[i].format().dtype == cue::CueDtype::kFloat32) {
        // The cue's own frame shape: plucker with size_px differs from the RGB's.
        AppendFloat32(demo.float32_arrays[key], view->cues.at(i).FrameShape(cues[i]),
                      view->cues.at(i).values);
      } else {
        AppendImage(demo.images[key], view->cues.at(i).image);
      }
    }
  }
}

// Records one step into `demo` (DESIGN.md's obs keys).
void Record(io::DemoRecord& demo, const sim::World& world, const Frame& f, const sim::Action& a,
            const std::vector<cue::CueSpec>& cues) {
  for (int k = 0; k < 7; ++k) demo.actions.push_back(static_cast<float>(a[k]));
  const std::vector<double> s = world.GetState();
  demo.state_size = static_cast<int>(s.size());
  demo.states.insert(demo.states.end(), s.begin(), s.end());
  AppendImage(demo.images[std::string(kFrontDatasetView) + "_rgb"], f.front.rgb);
  AppendImage(demo.images[std::string(kWristDatasetView) + "_rgb"], f.wrist.rgb);
  RecordCues(demo, f, cues);
  AppendArray(demo.arrays["ee_pos"], {3}, f.ee_pos.data(), 3);
  AppendArray(demo.arrays["ee_ori"], {3}, f.ee_ori.data(), 3);
  AppendArray(demo.arrays["gripper_states"], {2}, f.fingers.data(), 2);
  AppendArray(demo.arrays["joint_states"], {static_cast<int>(f.joints.size())}, f.joints.data(),
              static_cast<int>(f.joints.size()));
  AppendMatrix(demo.arrays["agentview_intrinsics"], f.front.cue_camera.intrinsics.K());
  AppendMatrix(demo.arrays["agentview_extrinsics"], f.front.cue_camera.T_cw());
  AppendMatrix(demo.arrays["eye_in_hand_intrinsics"], f.wrist.cue_camera.intrinsics.K());
  AppendMatrix(demo.arrays["eye_in_hand_extrinsics"], f.wrist.cue_camera.T_cw());
}

std::string EnvArgs(const task::TaskSpec& task, const DemoOptions& o) {
  return core::Json{{"task", task::TaskToJson(task)},
                    {"task_name", task.name},
                    {"harness", "axisbench"},
                    {"harness_version", core::Version()},
                    {"seed", o.seed},
                    {"episodes", o.episodes},
                    {"keep_failed", o.keep_failed},
                    {"azimuths_deg", o.azimuths_deg}}
      .dump();
}

// The cues a demo command records.
std::vector<cue::CueSpec> DemoCues(const task::TaskSpec& task, const DemoOptions& o) {
  return o.cues ? cue::SelectCues(*o.cues, task.cues) : task.cues;
}

ObservationConfig CueObservation(std::vector<cue::CueSpec> cues) {
  ObservationConfig c;
  c.cue_list = std::move(cues);
  return c;
}

struct LogLine {
  int index;
  bool kept, success;
};

std::vector<LogLine> ReadLog(const fs::path& log) {
  std::vector<LogLine> out;
  std::ifstream in(log);
  LogLine l;
  while (in >> l.index >> l.kept >> l.success) out.push_back(l);
  return out;
}

}  // namespace

void RecordDemoPart(const DemoOptions& o, const task::TaskSpec& task, int k, int n,
                    const fs::path& path, const fs::path& log) {
  io::DemoWriter writer(path, EnvArgs(task, o));
  const std::vector<cue::CueSpec> cues = DemoCues(task, o);
  // The world model is built once per worker (URDFs parsed, meshes loaded once), and one world
  // of it is reset to each episode's placement: a reset world steps, and records states, bit
  // for bit as a fresh one, so the file does not depend on the worker count and every demo
  // replays from its first state (ReplayDemo's fresh world).
  const auto model = std::make_shared<const sim::WorldModel>(task::MakeWorldSpec(task));
  std::optional<sim::World> world;
  Observer observer(task, model->VisualModel(), CueObservation(cues));
  EpisodeOptions eo;
  eo.build_observation = false;  // the expert reads the world, not the observation
  for (int i = k; i < o.episodes; i += n) {
    core::Rng rng = core::Rng::ForEpisode(o.seed, static_cast<uint64_t>(i));
    const task::InitialPlacement placement = task::SampleInitialPlacement(task, rng);
    const uint64_t expert_seed = rng.NextU64();
    if (world) {
      world->Reset(task::SimPlacement(task, placement));
    } else {
      world.emplace(model, task::SimPlacement(task, placement));
    }
    const double azimuth = o.azimuths_deg[static_cast<size_t>(i) % o.azimuths_deg.size()];
    observer.SetEpisode(azimuth, {}, expert_seed);
    ExpertPolicy expert(task, *world, expert_seed);
    io::DemoRecord demo;
    demo.seed = expert_seed;
    demo.attributes["azimuth_offset_deg"] = azimuth;
    demo.attributes["azimuth_deg"] = task.cameras.front.azimuth_deg + azimuth;
    const EpisodeStats s = RunEpisode(
        *world, observer, expert, task, eo,
        [&](const sim::World& w, const Frame& f, const sim::Action& a) {
          Record(demo, w, f, a, cues);
        });
    if (!s.error.empty()) throw Error("demo episode " + std::to_string(i) + ": " + s.error);
    demo.success = s.success;
    const int t = demo.num_samples();
    demo.rewards.assign(t, 0);
    demo.dones.assign(t, 0);
    if (t > 0) {
      demo.dones.back() = 1;
      if (s.success) demo.rewards.back() = 1;
    }
    const bool keep = t > 0 && (s.success || o.keep_failed);
    if (keep) writer.AddDemo(demo);
    std::ofstream(log, std::ios::app) << i << " " << keep << " " << s.success << "\n";
  }
  writer.Close();
}

core::Json DemoSummary::ToJson() const {
  return {{"episodes", attempted}, {"kept", kept}, {"failed", failed},
          {"expert", score::RateJson(attempted - failed, attempted)},
          {"demos_per_min", demos_per_min()}, {"wall_s", wall_s}};
}

DemoSummary GenerateDemos(const DemoOptions& o) {
  if (o.episodes < 1) throw InputError("--episodes must be at least 1");
  if (o.workers < 1) throw InputError("--workers must be at least 1");
  if (o.azimuths_deg.empty()) throw InputError("--azimuths needs at least one value");
  for (double a : o.azimuths_deg) {
    if (!(a >= -180.0 && a <= 180.0)) {
      throw InputError("--azimuths: " + std::to_string(a) + " out of range [-180, 180] degrees");
    }
  }
  const task::TaskSpec task = task::LoadTask(o.task);
  const std::vector<cue::CueSpec> cues = DemoCues(task, o);  // unknown names fail here
  const auto t0 = std::chrono::steady_clock::now();
  const int n = std::min(o.workers, o.episodes);
  const fs::path work = o.out.string() + ".work";
  fs::remove_all(work);
  fs::create_directories(work);
  ProgressLine line(o.progress);
  auto progress = [&](bool final) {
    int done = 0, kept = 0;
    for (int k = 0; k < n; ++k) {
      for (const auto& l : ReadLog(work / ("part" + std::to_string(k) + ".log"))) {
        ++done;
        kept += l.kept;
      }
    }
    const double rate = line.minutes() > 0 ? done / line.minutes() : 0;
    char text[200];
    std::snprintf(text, sizeof text,
                  "demo: %d/%d done, %.1f episodes/min, ETA %.1f min, kept %d, failed %d", done,
                  o.episodes, rate, rate > 0 ? (o.episodes - done) / rate : 0.0, kept,
                  done - kept);
    line.Print(text, final);
  };
  const std::vector<int> codes = RunWorkers(
      n, "demo",
      [&](int k) {
        RecordDemoPart(o, task, k, n, work / ("part" + std::to_string(k) + ".hdf5"),
                       work / ("part" + std::to_string(k) + ".log"));
        return 0;
      },
      [&] { progress(false); });
  progress(true);
  bool failed = false;
  for (int c : codes) failed = failed || c != 0;
  if (failed) throw Error("demo: a worker failed (see above); nothing written to " + o.out.string());

  // Merge the parts in episode order.
  DemoSummary summary;
  std::vector<std::unique_ptr<io::DemoReader>> readers;
  std::vector<std::vector<LogLine>> logs;
  for (int k = 0; k < n; ++k) {
    readers.push_back(std::make_unique<io::DemoReader>(work / ("part" + std::to_string(k) + ".hdf5")));
    logs.push_back(ReadLog(work / ("part" + std::to_string(k) + ".log")));
  }
  io::DemoWriter writer(o.out, EnvArgs(task, o));
  writer.SetDataAttribute("cues", cue::CueRecordListJson(cues).dump());
  std::vector<int> next_line(n, 0), next_demo(n, 0);
  for (int i = 0; i < o.episodes; ++i) {
    const int k = i % n;
    const LogLine& l = logs[k].at(next_line[k]++);
    if (l.index != i) throw InternalError("demo merge: episode order");
    ++summary.attempted;
    summary.failed += !l.success;
    if (!l.kept) continue;
    writer.AddDemo(readers[k]->Read(next_demo[k]++, true));
    ++summary.kept;
  }
  writer.Close();
  readers.clear();
  fs::remove_all(work);
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

ReplayResult ReplayDemo(const fs::path& file, int k) {
  const io::DemoReader reader(file);
  const io::DemoRecord demo = reader.Read(k);
  const core::Json env = core::Json::parse(reader.env_args());
  const task::TaskSpec task = task::ParseTask(env.at("task"), file.string() + ": env_args.task");
  // The episode's own placement (where articulated bases stand, which the state does not
  // hold, and the bodies' creation poses): recomputed from the run seed, the episode found by
  // the expert seed its generator drew after the placement (RunDemoWorker).
  task::InitialPlacement placement = task::DefaultPlacement(task);
  const uint64_t run_seed = env.at("seed").get<uint64_t>();
  const int episodes = env.at("episodes").get<int>();
  bool found = false;
  for (int i = 0; i < episodes && !found; ++i) {
    core::Rng rng = core::Rng::ForEpisode(run_seed, static_cast<uint64_t>(i));
    task::InitialPlacement p = task::SampleInitialPlacement(task, rng);
    if (rng.NextU64() == demo.seed) {
      placement = std::move(p);
      found = true;
    }
  }
  if (!found) {
    throw InputError(file.string() + ": demo_" + std::to_string(k) + ": no episode of run seed " +
                     std::to_string(run_seed) + " has expert seed " + std::to_string(demo.seed));
  }
  sim::World world(task::MakeWorldSpec(task), task::SimPlacement(task, placement));
  const int S = demo.state_size;
  if (S != world.state_size()) {
    throw InputError(file.string() + ": demo_" + std::to_string(k) + ": states have " +
                     std::to_string(S) + " columns, this build's world has " +
                     std::to_string(world.state_size()));
  }
  world.SetState(std::span(demo.states).subspan(0, S));
  task::SuccessTracker tracker(task);
  ReplayResult r;
  r.stored_success = demo.success;
  for (int t = 0; t < demo.num_samples(); ++t) {
    const std::vector<double> s = world.GetState();
    for (int j = 0; j < S; ++j) {
      r.max_state_error = std::max(r.max_state_error, std::abs(s[j] - demo.states[t * S + j]));
    }
    sim::Action a;
    for (int j = 0; j < 7; ++j) a[j] = demo.actions[t * 7 + j];
    world.Step(a);
    ++r.steps;
    r.replayed_success = tracker.Update(world) || r.replayed_success;
  }
  return r;
}


AddCuesSummary AddCuesToDemos(const AddCuesOptions& o) {
  if (o.cues.empty()) throw InputError("--cues: name at least one cue");
  std::error_code ec;
  if (o.out == o.demos || (fs::exists(o.out) && fs::equivalent(o.out, o.demos, ec))) {
    throw InputError("--out " + o.out.string() + " names the input file; write a copy elsewhere");
  }
  const io::DemoReader reader(o.demos);
  const core::Json env = core::Json::parse(reader.env_args());
  const task::TaskSpec task =
      task::ParseTask(env.at("task"), o.demos.string() + ": env_args.task");
  // Cues already in the file (their recorded definitions), then the task's.
  std::vector<cue::CueSpec> recorded;
  if (const auto text = reader.DataAttribute("cues")) {
    const core::Json j = core::Json::parse(*text);
    recorded = cue::ParseCueList(core::JsonPath(j, o.demos.string() + ": data.cues"));
  }
  const std::vector<cue::CueSpec> cues =
      cue::SelectCues(o.cues, cue::MergeCueLists(recorded, task.cues));
  // The copy's cues attribute: the recorded ones and the new ones, a new one replacing a
  // recorded one of its name.
  const std::vector<cue::CueSpec> listed = cue::MergeCueLists(cues, recorded);

  sim::World world(task::MakeWorldSpec(task),
                   task::SimPlacement(task, task::DefaultPlacement(task)));
  Observer observer(task, world.model().VisualModel(), CueObservation(cues));
  io::DemoWriter writer(o.out, reader.env_args());
  writer.SetDataAttribute("cues", cue::CueRecordListJson(listed).dump());
  AddCuesSummary summary;
  for (int k = 0; k < reader.num_demos(); ++k) {
    io::DemoRecord d = reader.Read(k, true);
    const int S = d.state_size;
    if (S != world.state_size()) {
      throw InputError(o.demos.string() + ": demo_" + std::to_string(k) + ": states have " +
                       std::to_string(S) + " columns, this build's world has " +
                       std::to_string(world.state_size()));
    }
    for (const char* view : {kFrontDatasetView, kWristDatasetView}) {
      for (const auto& c : cues) {
        const std::string key = std::string(view) + "_" + c.name;
        d.images.erase(key);
        d.arrays.erase(key);
        d.float32_arrays.erase(key);
      }
    }
    const auto az = d.attributes.find("azimuth_offset_deg");
    observer.SetEpisode(az != d.attributes.end() ? az->second : 0.0, {}, d.seed);
    io::DemoRecord added;
    for (int t = 0; t < d.num_samples(); ++t) {
      world.SetState(std::span(d.states).subspan(static_cast<size_t>(t) * S, S));
      RecordCues(added, observer.Observe(world), cues);
      ++summary.frames;
    }
    for (auto& [key, seq] : added.images) d.images[key] = std::move(seq);
    for (auto& [key, seq] : added.float32_arrays) d.float32_arrays[key] = std::move(seq);
    writer.AddDemo(d);
    ++summary.demos;
  }
  writer.Close();
  return summary;
}

}  // namespace axisbench::demo
