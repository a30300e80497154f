#include "axisbench/rollout/evaluate.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <optional>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>
#include <sstream>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/io/video.hpp"
#include "axisbench/policy/client.hpp"
#include "axisbench/policy/remote_policy.hpp"
#include "axisbench/rollout/episode.hpp"
#include "axisbench/rollout/provenance.hpp"
#include "axisbench/rollout/records.hpp"
#include "axisbench/rollout/workers.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::rollout {
namespace {

namespace fs = std::filesystem;

// The sweep's description of episode e.
core::Json SweepEpisodeRecord(const SweepSpec& sweep, const EpisodeSpec& e) {
  const auto& p = sweep.perturbations[e.perturbation];
  return {{"index", e.index},
          {"cell", {e.ix, e.iy}},
          {"xy", {e.xy.x(), e.xy.y()}},
          {"azimuth_offset_deg", sweep.azimuth_offsets_deg[e.azimuth]},
          {"perturbation_level", e.perturbation},
          {"perturbation",
           {{"rotation_deg", p.rotation_deg}, {"translation_cm", p.translation_cm},
            {"focal_pct", p.focal_pct}, {"principal_px", p.principal_px}}},
          {"repeat", e.repeat},
          {"seed", e.seed},
          {"in_distribution", e.in_distribution}};
}

// A policy message value as JSON for the record: arrays of numbers and short byte strings in
// full, large binary data described ("bytes (N)", "ndarray <f4 [2,3]").
core::Json ValueToJson(const policy::Value& v) {
  using K = policy::Value::Kind;
  switch (v.kind()) {
    case K::kNil: return nullptr;
    case K::kBool: return v.AsBool();
    case K::kInt: return v.AsInt();
    case K::kFloat: return v.AsDouble();
    case K::kString: return v.AsString();
    case K::kArray: {
      core::Json a = core::Json::array();
      for (const auto& e : v.AsArray()) a.push_back(ValueToJson(e));
      return a;
    }
    case K::kMap: {
      core::Json m = core::Json::object();
      for (const auto& [k, e] : v.AsMap()) m[k] = ValueToJson(e);
      return m;
    }
    case K::kBytes:
    case K::kNdArray: return v.Describe();
  }
  return v.Describe();
}

// DIR/policy_metadata.json: the metadata frame the server sent, written once per run (by the
// first worker to get there) for the report.
void RecordPolicyMetadata(const fs::path& dir, const policy::Map& metadata) {
  const fs::path path = dir / "policy_metadata.json";
  if (fs::exists(path)) return;
  core::Json j = core::Json::object();
  for (const auto& [k, v] : metadata) j[k] = ValueToJson(v);
  const fs::path tmp = path.string() + "." + std::to_string(::getpid()) + ".tmp";
  core::WriteJsonFile(tmp, j);
  fs::rename(tmp, path);
}

struct WorkerResult {
  int ran = 0, errors = 0;
  bool stopped = false;
  std::string reason;
};

// Where a worker's time went (EvalOptions::record_timing), seconds.
struct WorkerTiming {
  double advance_s = 0;      // stepping: physics, rendering and cues of every control step
  double observation_s = 0;  // building the policy observations
  double submit_s = 0;       // encoding and sending requests
  double collect_s = 0;      // waiting for replies and decoding them
  int requests = 0, observations = 0;

  core::Json ToJson() const {
    rusage u{};
    ::getrusage(RUSAGE_SELF, &u);  // the whole worker, rendering threads included
    const double cpu_s = static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
    return {{"advance_s", advance_s}, {"observation_s", observation_s}, {"submit_s", submit_s},
            {"collect_s", collect_s}, {"cpu_s", cpu_s}, {"requests", requests},
            {"observations", observations}};
  }
};

// Adds the seconds `f` takes to `total`.
template <typename F>
void Timed(double& total, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

policy::ClientOptions ClientOptionsOf(const EvalOptions& o) {
  policy::ClientOptions client;
  client.connect_timeout_s = o.connect_timeout_s;
  client.request_timeout_s = o.request_timeout_s;
  return client;
}

// Connects to the policy server; when it cannot be reached, the message says so, names the
// url and the option that sets how long to wait (the parent's probe and each worker use it).
template <typename Client, typename... Args>
std::unique_ptr<Client> Connect(const EvalOptions& o, Args... args) {
  try {
    return std::make_unique<Client>(o.policy_url, ClientOptionsOf(o), args...);
  } catch (const InputError&) {
    throw;  // the server answered with something that is not metadata: its message says so
  } catch (const Error& e) {
    char waited[32];
    std::snprintf(waited, sizeof waited, "%g", o.connect_timeout_s);
    throw Error("cannot reach the policy server at " + o.policy_url +
                " (waited --connect-timeout " + waited + " s; is it running?): " + e.what());
  }
}

using Clock = std::chrono::steady_clock;

// One episode a worker holds: its world (made for the first episode, reset for the next), its
// observer (sharing the worker's renderer), its video and the episode in progress. Held by
// pointer: the step callback refers to it.
struct Slot {
  int index = -1;
  std::unique_ptr<sim::World> world;
  std::unique_ptr<Observer> observer;
  std::unique_ptr<io::VideoWriter> video;
  core::Image tile, blank;
  std::optional<Episode> episode;
};

// Slots that share one policy (one connection) and have at most one request at the server.
struct Group {
  std::vector<std::unique_ptr<Slot>> slots;
  std::unique_ptr<policy::Policy> policy;
  std::vector<Slot*> asked;  // the slots whose observations are in the request, in its order
  Clock::time_point sent;
};

// The step callback that adds each step's views to the slot's video: each rendered view's RGB,
// then its first image cue at the RGB's size (black if there is none). A view the sweep does
// not render (observation.wrist false) is left out.
StepCallback VideoRecorder(Slot& slot) {
  return [&slot](const sim::World&, const Frame& f, const sim::Action&) {
    const Observer& observer = *slot.observer;
    auto first_image_cue = [&](const View& v) -> const core::Image* {
      for (size_t i = 0; i < observer.cues().size(); ++i) {
        const core::Image& c = v.cues[i].image;
        if (observer.cues()[i].format().dtype == cue::CueDtype::kUint8 && c.height == v.rgb.height) {
          return &c;
        }
      }
      slot.blank.Resize(v.rgb.width, v.rgb.height);
      return &slot.blank;
    };
    std::vector<const core::Image*> views;
    for (const View* v : {&f.front, &f.wrist}) {
      if (v->rgb.height > 0) views.push_back(&v->rgb);
    }
    for (const View* v : {&f.front, &f.wrist}) {
      if (v->rgb.height > 0) views.push_back(first_image_cue(*v));
    }
    io::TileHorizontally(views, &slot.tile);
    // The stage reached so far, over the frames (the episode is the slot's, running).
    const Episode& e = *slot.episode;
    const std::string stage = e.furthest_stage_name();
    io::DrawCaption(&slot.tile, "step " + std::to_string(e.stats().steps) + "   stage: " +
                                    (stage.empty() ? "none yet" : stage));
    slot.video->Add(slot.tile);
  };
}

// Runs `todo` (episode indices) in this process, holding up to `o.batch` episodes per request.
// With a batch above one, two groups of that many episodes alternate, each on its own
// connection: one group steps while the other's request is at the server. An episode's
// outcome depends on its index only, not on the batch, its slot or its neighbours.
WorkerResult RunWorker(const EvalOptions& o, const EpisodePlan& plan, const std::vector<int>& todo) {
  WorkerResult r;
  if (todo.empty()) return r;
  const bool batched = o.batch > 1;
  // The world model is built once per worker (URDFs parsed, meshes loaded once), and each slot
  // holds one world of it, reset to each of its episodes' placements (a reset world steps bit
  // for bit as a fresh one: evaluate_test's WorldReuseTest). One renderer per worker, shared
  // by the slots' observers.
  const task::TaskSpec& task = *plan.task;
  const auto model = std::make_shared<const sim::WorldModel>(task::MakeWorldSpec(task));
  ObservationConfig observation = plan.observation;
  observation.render_unsent = o.video != EvalOptions::Video::kNone;  // the video shows them
  const Observer renderer_owner(task, model->VisualModel(), observation);
  EpisodeOptions eo;
  eo.max_steps = plan.max_steps;
  eo.replan_steps = plan.replan_steps;
  eo.stages = plan.stages;

  std::vector<Group> groups(batched ? 2 : 1);
  for (Group& g : groups) {
    if (!o.episode_policy) {  // (with one, start() makes each episode's)
      g.policy = o.in_process_policy ? o.in_process_policy()
                                     : Connect<policy::RemotePolicy>(o, batched);
    }
    for (int i = 0; i < o.batch; ++i) {
      auto slot = std::make_unique<Slot>();
      slot->observer = renderer_owner.Sibling();
      g.slots.push_back(std::move(slot));
    }
  }

  size_t next = 0;  // into todo
  // Starts the next episode of the share in `slot`; false when there is none. Its initial state
  // depends on the plan's setup of its index only.
  const auto start = [&](Group& g, Slot& slot) {
    slot.episode.reset();
    slot.video.reset();
    if (next == todo.size()) return false;
    const int index = todo[next++];
    slot.index = index;
    const EpisodeSetup setup = plan.setup(index);
    sim::Placement placement = task::SimPlacement(task, setup.placement);
    if (slot.world) {
      slot.world->Reset(std::move(placement));
    } else {
      slot.world = std::make_unique<sim::World>(model, std::move(placement));
    }
    slot.observer->SetEpisode(setup.azimuth_offset_deg, setup.camera_errors);
    if (o.episode_policy) g.policy = o.episode_policy(*slot.world, task, setup.seed);
    StepCallback record;
    if (o.video != EvalOptions::Video::kNone) {
      const fs::path path = o.out / "videos" / ("episode_" + std::to_string(index) + ".mp4");
      fs::create_directories(path.parent_path());
      slot.video = std::make_unique<io::VideoWriter>(path, task.physics.control_hz);
      record = VideoRecorder(slot);
    }
    // A policy shared by a batch is not reset: those over the wire keep no episode state.
    if (g.slots.size() == 1) g.policy->Reset();
    EpisodeOptions options = eo;
    options.episode_id = index;
    slot.episode.emplace(*slot.world, *slot.observer, task, options, std::move(record));
    return true;
  };

  int consecutive_errors = 0;
  bool metadata_recorded = false;
  WorkerTiming timing;
  const auto finish = [&](Group& g, Slot& slot) {
    const EpisodeStats& s = slot.episode->stats();
    if (slot.video && slot.video->frames() > 0 &&
        (o.video == EvalOptions::Video::kAll || !s.success)) {
      slot.video->Close();
    }
    if (s.error.empty() && !metadata_recorded) {
      RecordPolicyMetadata(o.out, g.policy->metadata());
      metadata_recorded = true;
    }
    core::Json record = plan.describe(slot.index);
    record.update(EpisodeOutcome(s));
    AppendEpisode(o.out, record);
    ++r.ran;
    r.errors += !s.error.empty();
  };

  int active = 0;
  for (Group& g : groups) {
    for (auto& slot : g.slots) active += start(g, *slot);
  }
  while (active > 0) {
    for (Group& g : groups) {
      if (!g.asked.empty()) {
        // The answers, each to its episode. The worker's breaker counts requests in which every
        // entry failed (a transport failure fails them all), and any entry answered well resets
        // it: a bad entry fails its own episode alone, however often it comes.
        std::vector<policy::BatchReply> replies;
        Timed(timing.collect_s, [&] { replies = g.policy->Collect(); });
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - g.sent).count();
        std::string last_error;
        bool healthy = false;
        for (size_t i = 0; i < g.asked.size(); ++i) {
          Episode& e = *g.asked[i]->episode;
          if (replies[i].error.empty()) {
            e.Deliver(replies[i].chunk, ms);
          } else {
            e.Fail(replies[i].error);
          }
          // Delivering ends an episode only when its actions are bad (NaN, none).
          if (e.ended()) {
            last_error = e.stats().error;
          } else {
            healthy = true;
          }
        }
        g.asked.clear();
        if (healthy) {
          consecutive_errors = 0;
        } else if (++consecutive_errors >= o.max_consecutive_errors) {
          r.stopped = true;
          r.reason = std::to_string(consecutive_errors) +
                     (batched ? " policy requests in a row failed for every episode they held "
                                "(last: "
                              : " episodes in a row ended in an error (last: ") +
                     last_error + ")";
          for (auto& slot : g.slots) {
            if (slot->episode && slot->episode->ended()) finish(g, *slot);
          }
          return r;
        }
      }
      // Every episode of the group runs until it needs the policy; one that ends is recorded
      // and its slot takes the next episode of the share.
      std::vector<policy::Observation> batch;
      for (auto& slot : g.slots) {
        while (slot->episode) {
          Timed(timing.advance_s, [&] { slot->episode->Advance(); });
          if (!slot->episode->ended()) break;
          finish(g, *slot);
          if (!start(g, *slot)) --active;
        }
        if (slot->episode) {
          Timed(timing.observation_s, [&] { batch.push_back(slot->episode->TakeObservation()); });
          g.asked.push_back(slot.get());
        }
      }
      if (!batch.empty()) {
        ++timing.requests;
        timing.observations += static_cast<int>(batch.size());
        g.sent = Clock::now();
        Timed(timing.submit_s, [&] { g.policy->Submit(std::move(batch)); });
      }
    }
  }
  if (o.record_timing) {
    fs::create_directories(o.out / "timing");
    core::WriteJsonFile(o.out / "timing" / ("worker_" + std::to_string(::getpid()) + ".json"),
                        timing.ToJson());
  }
  return r;
}

int CountLines(const fs::path& path) {
  std::ifstream in(path);
  int n = 0;
  std::string line;
  while (std::getline(in, line)) n += !line.empty();
  return n;
}

}  // namespace

void ValidateOptions(const EvalOptions& o) {
  if (o.workers < 1) throw InputError("--workers must be at least 1");
  if (o.batch < 1) throw InputError("--batch must be at least 1");
  if (o.episode_policy && o.batch != 1) throw InputError("--batch: an in-process policy takes 1");
  if (o.in_this_process && o.workers != 1) {
    throw InputError("workers: a policy run in this process takes 1");
  }
  if (!o.in_process_policy && !o.episode_policy) {
    if (o.policy_url.empty()) throw InputError("--policy: a ws://HOST:PORT address is required");
    policy::ParseWebsocketUrl(o.policy_url, "--policy");
  }
  if (!(o.connect_timeout_s > 0)) throw InputError("--connect-timeout must be positive");
  if (!(o.request_timeout_s > 0)) throw InputError("--request-timeout must be positive");
  if (o.limit < -1) throw InputError("--limit must be 0 or more");
  if (o.out.empty()) throw InputError("--out: a run directory is required");
  if (fs::exists(o.out) && !fs::is_directory(o.out)) {
    throw InputError("--out \"" + o.out.string() + "\": exists and is not a directory");
  }
}

namespace {

// A batch above one needs a server that says it takes one: its metadata's "max_batch".
void CheckBatchSize(const EvalOptions& o, const policy::Map& metadata) {
  if (o.batch == 1) return;
  const auto it = metadata.find("max_batch");
  const std::string flag = "--batch " + std::to_string(o.batch);
  if (it == metadata.end() || it->second.kind() != policy::Value::Kind::kInt) {
    throw InputError(flag + ": the policy server at " + o.policy_url +
                     " does not advertise \"max_batch\" in its metadata, so it answers one "
                     "observation per request; use --batch 1");
  }
  if (it->second.AsInt() < o.batch) {
    throw InputError(flag + ": the policy server at " + o.policy_url + " takes at most " +
                     std::to_string(it->second.AsInt()) + " observations per request (max_batch)");
  }
}

// The metadata's "observation_keys" (nullopt: absent).
std::optional<std::vector<std::string>> ObservationKeysOf(const EvalOptions& o,
                                                          const policy::Map& metadata) {
  const auto it = metadata.find("observation_keys");
  if (it == metadata.end()) return std::nullopt;
  const auto bad = [&] {
    return InputError("the policy server at " + o.policy_url +
                      ": its metadata's \"observation_keys\": expected a list of key names, "
                      "got " + it->second.Describe());
  };
  if (!it->second.is_array()) throw bad();
  std::vector<std::string> keys;
  for (const policy::Value& k : it->second.AsArray()) {
    if (k.kind() != policy::Value::Kind::kString) throw bad();
    keys.push_back(k.AsString());
  }
  return keys;
}

}  // namespace

std::optional<std::vector<std::string>> ProbePolicyServer(const EvalOptions& o) {
  if (o.in_process_policy || o.episode_policy) return std::nullopt;
  const auto probe = Connect<policy::PolicyClient>(o);
  CheckBatchSize(o, probe->metadata());
  auto keys = ObservationKeysOf(o, probe->metadata());
  probe->Close();
  return keys;
}

ObservationConfig NarrowObservation(ObservationConfig observation, const task::TaskSpec& task,
                                    const std::optional<std::vector<std::string>>& keys,
                                    const std::string& url, const std::string& what) {
  if (!keys) return observation;
  const sim::WorldModel model(task::MakeWorldSpec(task));
  const std::vector<std::string> sent = ObservationKeys(task, model, observation);
  for (const std::string& k : *keys) {
    if (std::find(sent.begin(), sent.end(), k) != sent.end()) continue;
    std::string list;
    for (const std::string& s : sent) list += (list.empty() ? "" : ", ") + s;
    const bool privileged = k.rfind("privileged/", 0) == 0 && !observation.privileged;
    throw InputError("the policy server at " + url + " reads \"" + k +
                     "\" (its metadata's observation_keys), which " + what + " does not send" +
                     (privileged ? " (eval --privileged sends privileged/* keys)" : "") +
                     "; it sends: " + list);
  }
  observation.keys = keys;
  return observation;
}

namespace {
constexpr int kLockAttempts = 60, kLockRetryMs = 50;  // 3 s
}  // namespace

RunLock::RunLock(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path path = dir / ".lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(path.string() + ": cannot open the run's lock file");
  // A run killed a moment ago may still have workers exiting (they die with it, but not at
  // the same instant, and they share its lock): wait a little before calling it busy.
  bool locked = false;
  for (int k = 0; k < kLockAttempts && !locked; ++k) {
    locked = ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
    if (!locked) std::this_thread::sleep_for(std::chrono::milliseconds(kLockRetryMs));
  }
  if (!locked) {
    char pid[32] = {0};
    const ssize_t n = ::pread(fd_, pid, sizeof pid - 1, 0);
    ::close(fd_);
    fd_ = -1;
    std::string holder = n > 0 ? std::string(pid, static_cast<size_t>(n)) : "?";
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    throw InputError("--out " + dir.string() + ": another run is writing there (pid " + holder +
                     "); wait for it to end, or use another --out");
  }
  const std::string text = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, text.data(), text.size(), 0) < 0) {
    // The lock holds whether or not the pid could be written: it only names the holder.
  }
}

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

PlanOutcome RunPlan(const EvalOptions& o, const EpisodePlan& plan, const std::vector<int>& todo,
                    int already_done, int total) {
  const fs::path episodes = o.out / kEpisodesFile;
  const int base = CountLines(episodes);
  ProgressLine line(o.progress);
  // Reads only what the workers appended since the last call.
  std::ifstream tail;
  std::string pending;
  int records = 0, ok = 0;
  auto progress = [&](bool final) {
    if (!tail.is_open()) tail.open(episodes);  // the first worker creates the file
    tail.clear();
    for (std::string l; std::getline(tail, l);) {
      if (tail.eof()) {  // no newline yet: the line is still being written
        pending += l;
        break;
      }
      const std::string line_text = pending + l;
      pending.clear();
      try {
        const core::Json rec = core::Json::parse(line_text);
        ++records;
        ok += rec["success"].get<bool>();
      } catch (const nlohmann::json::exception&) {
        // A torn line left by a crash before this run: not an episode of this run.
      }
    }
    const int now = records - base;
    const double rate = line.minutes() > 0 ? now / line.minutes() : 0;
    const int left = static_cast<int>(todo.size()) - now;
    char text[240];
    std::snprintf(text, sizeof text, "%s: %d/%d done, success %d/%d, %.1f episodes/min, ETA %.1f min",
                  plan.label.c_str(), already_done + now, total, ok, records, rate,
                  rate > 0 ? left / rate : 0.0);
    line.Print(text, final);
  };

  // Each worker process takes every n-th episode of the list. A worker that fails says why
  // through `worker_errors`, not on stderr: the parent makes it the last line.
  PlanOutcome out;
  if (todo.empty()) return out;
  const int n = std::min<int>(o.workers, static_cast<int>(todo.size()));
  if (o.in_this_process) {
    AXB_CHECK(n == 1, "RunPlan: in_this_process takes one worker");
    try {
      const WorkerResult r = RunWorker(o, plan, todo);
      if (r.stopped) {
        out.stopped = true;
        out.reason = "worker 0: " + r.reason;
      }
    } catch (const std::exception& e) {  // as a forked worker reports what it threw
      out.stopped = true;
      out.reason = std::string("worker 0: ") + e.what();
    }
    progress(true);
    return out;
  }
  std::vector<std::string> worker_errors;
  const std::vector<int> codes = RunWorkers(
      n, "eval",
      [&](int k) {
        std::vector<int> mine;
        for (size_t i = k; i < todo.size(); i += n) mine.push_back(todo[i]);
        const WorkerResult r = RunWorker(o, plan, mine);
        if (r.stopped) throw Error(r.reason);
        return 0;
      },
      [&] { progress(false); }, &worker_errors);
  progress(true);
  int failed = 0;
  for (size_t k = 0; k < codes.size(); ++k) {
    if (codes[k] == 0) continue;
    if (failed++ > 0) continue;  // the first failure is the message; the others are counted
    out.stopped = true;
    out.reason = "worker " + std::to_string(k) + ": " +
                 (codes[k] < 0               ? std::string("was killed by a signal")
                  : worker_errors[k].empty() ? "exited with code " + std::to_string(codes[k])
                                             : worker_errors[k]);
  }
  if (failed == 2) out.reason += " (another worker failed too)";
  if (failed > 2) out.reason += " (" + std::to_string(failed - 1) + " other workers failed too)";
  return out;
}

EpisodePlan SweepPlan(const task::TaskSpec& task, const SweepSpec& sweep) {
  EpisodePlan plan;
  plan.task = &task;
  plan.label = "eval";
  plan.observation = sweep.observation;
  plan.max_steps = sweep.max_steps;
  plan.replan_steps = sweep.replan_steps;
  plan.setup = [&task, &sweep](int index) {
    const EpisodeSpec e = EnumerateEpisode(task, sweep, index);
    EpisodeSetup setup;
    setup.placement = EpisodePlacement(task, sweep, e);
    setup.azimuth_offset_deg = sweep.azimuth_offsets_deg[e.azimuth];
    setup.camera_errors = Observer::DrawCameraErrors(sweep.perturbations[e.perturbation], e.seed);
    setup.seed = e.seed;
    return setup;
  };
  plan.describe = [&task, &sweep](int index) {
    return SweepEpisodeRecord(sweep, EnumerateEpisode(task, sweep, index));
  };
  return plan;
}

EvalSummary RunEvaluation(const EvalOptions& o, const RecordedHook& on_recorded) {
  ValidateOptions(o);
  const task::TaskSpec task = task::LoadTask(o.task);
  SweepSpec sweep = LoadSweep(o.sweep);
  sweep.observation.privileged = sweep.observation.privileged || o.privileged;
  if (o.cues) {
    sweep.observation.cue_list = cue::SelectCues(
        *o.cues, cue::MergeCueLists(sweep.observation.cue_list.value_or(
                                        std::vector<cue::CueSpec>{}),
                                    task.cues));
  }
  EnumerateEpisode(task, sweep, 0);  // validates the grid object before any work
  const task::StageList stages = task::LoadStages(task);  // a bad stage file fails here

  EvalSummary summary;
  std::vector<int> todo;
  {
    const std::set<int> finished = FinishedEpisodes(o.out);
    for (int i = 0; i < EpisodeCount(sweep); ++i) {
      if (!o.shard.Contains(i)) continue;
      ++summary.total;
      if (finished.count(i)) {
        ++summary.already_done;
      } else if (o.limit < 0 || static_cast<int>(todo.size()) < o.limit) {
        todo.push_back(i);
      }
    }
  }
  // The server must answer before the run directory is touched. The probe's connection is
  // closed before any worker forks: no socket or I/O state crosses a fork. The workers then
  // render, compute and send only the keys it says its policy reads.
  if (!todo.empty()) {
    sweep.observation =
        NarrowObservation(sweep.observation, task, ProbePolicyServer(o), o.policy_url, "this run");
  }
  const RunLock lock(o.out);
  const std::set<int> done = PrepareResume(o.out);
  core::Json config = {
      {"task", task.name},
      {"task_file", o.task.string()},
      {"sweep", SweepToJson(sweep)},
      {"policy", o.in_process_policy || o.episode_policy ? "in-process" : o.policy_url},
      {"shard", std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count)},
      {"workers", o.workers},
      {"batch", o.batch},
      {"stages", StagesRecord(stages)},
      {"machine", DescribeRunHost()}};
  core::WriteJsonFile(o.out / "config.json", config);

  EpisodePlan plan = SweepPlan(task, sweep);
  plan.stages = &stages;
  const PlanOutcome total = RunPlan(o, plan, todo, summary.already_done, summary.total);
  const fs::path episodes = o.out / kEpisodesFile;
  for (const auto& rec : ReadEpisodes(o.out)) {
    if (!done.count(rec["index"].get<int>())) {
      ++summary.ran;
      summary.errors += !rec["error"].is_null();
    }
  }
  summary.stopped = total.stopped;
  summary.stop_reason = total.reason;
  for (const auto& rec : ReadEpisodes(o.out)) summary.successes += rec["success"].get<bool>();
  // A run that recorded nothing has no report; its error says why.
  if (on_recorded && (!summary.stopped || fs::exists(episodes))) on_recorded(task);
  if (summary.stopped) {
    throw Error("eval stopped early: " + summary.stop_reason + "; " + std::to_string(summary.ran) +
                " episodes recorded; rerun with the same --out to finish");
  }
  return summary;
}

}  // namespace axisbench::rollout
