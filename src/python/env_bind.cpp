// Env (one episode environment, env.hpp) and VectorEnv (N of them stepped on C++ threads).
#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <condition_variable>
#include <cstring>
#include <functional>
#include <mutex>
#include <thread>

#include "axisbench/core/error.hpp"
#include "axisbench/rollout/records.hpp"
#include "convert.hpp"
#include "env.hpp"
#include "native.hpp"

namespace axisbench::python {
namespace {

py::array Matrix(const Eigen::MatrixXd& m) {
  py::array_t<double> out({m.rows(), m.cols()});
  auto r = out.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) r(i, j) = m(i, j);
  }
  return out;
}

py::dict Stats(const SimEnv& env) {
  py::dict d = JsonToPython(rollout::EpisodeOutcome(env.stats()));
  d["furthest_stage"] = env.furthest_stage();
  return d;
}

py::tuple StepTuple(StepResult r) {
  return py::make_tuple(ToPython(r.observation), r.reward, r.terminated, r.truncated);
}

// One thread that runs the jobs given to it in order: an environment's EGL context is current
// on the thread that made it, so each environment is made and stepped on one thread only.
class Worker {
 public:
  Worker() : thread_([this] { Loop(); }) {}
  ~Worker() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void Post(std::function<void()> job) {
    {
      std::lock_guard lock(mutex_);
      job_ = std::move(job);
      done_ = false;
    }
    cv_.notify_all();
  }
  void Wait() {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [this] { return done_; });
  }

 private:
  void Loop() {
    std::unique_lock lock(mutex_);
    while (true) {
      cv_.wait(lock, [this] { return stop_ || job_; });
      if (stop_) return;
      auto job = std::move(job_);
      job_ = nullptr;
      lock.unlock();
      job();
      lock.lock();
      done_ = true;
      cv_.notify_all();
    }
  }
  std::mutex mutex_;
  std::condition_variable cv_;
  std::function<void()> job_;
  bool done_ = true, stop_ = false;
  std::thread thread_;
};

// N environments of one configuration, environment i on thread i % threads. Autoreset as
// gymnasium's NEXT_STEP mode: the step after an episode ended resets that environment (its
// action ignored). After reset(seed), environment i's k-th episode is reset(seed, {"index":
// i + k N}): the episodes `axisbench demo --seed seed` would record, whatever the thread count.
class VectorEnv {
 public:
  VectorEnv(const EnvConfig& config, int n, int threads) : n_(n) {
    if (n < 1) throw InputError("num_envs must be at least 1, got " + std::to_string(n));
    if (threads < 1) throw InputError("threads must be at least 1, got " + std::to_string(threads));
    threads = std::min(threads, n);
    for (int t = 0; t < threads; ++t) workers_.push_back(std::make_unique<Worker>());
    envs_.resize(n);
    // Made one after another: EGL displays are initialised on one thread at a time.
    for (int i = 0; i < n; ++i) {
      std::string error;
      Worker& w = *workers_[i % threads];
      w.Post([&, i] {
        try {
          envs_[i] = std::make_unique<SimEnv>(config);
        } catch (const std::exception& e) {
          error = e.what();
        }
      });
      w.Wait();
      if (!error.empty()) throw InputError(error);
    }
    next_index_.assign(n, 0);
    seed_.assign(n, 0);
    pending_reset_.assign(n, false);
  }
  ~VectorEnv() {
    // Each environment is destroyed on its thread (its GL objects with its context current).
    for (int i = 0; i < n_; ++i) {
      Worker& w = *workers_[i % workers_.size()];
      w.Post([this, i] { envs_[i].reset(); });
      w.Wait();
    }
  }

  int size() const { return n_; }
  SimEnv& env(int i) { return *envs_.at(i); }

  std::vector<policy::Map> Reset(uint64_t seed, const std::string& options) {
    std::vector<policy::Map> obs(n_);
    for (int i = 0; i < n_; ++i) {
      seed_[i] = seed;
      next_index_[i] = i;
    }
    Run([&](int i) { obs[i] = ResetOne(i, options); });
    return obs;
  }

  // Returns each environment's result and whether it was reset instead of stepped.
  std::vector<StepResult> Step(const std::vector<policy::Action>& actions, std::vector<bool>* reset) {
    if (static_cast<int>(actions.size()) != n_) {
      throw InputError("step: expected " + std::to_string(n_) + " actions, got " +
                       std::to_string(actions.size()));
    }
    for (int i = 0; i < n_; ++i) {
      if (!envs_[i]->started()) throw InputError("step: call reset() first");
    }
    std::vector<StepResult> out(n_);
    reset->assign(n_, false);
    std::vector<char> was_reset(n_, 0);
    Run([&](int i) {
      if (pending_reset_[i]) {
        out[i].observation = ResetOne(i, "{}");
        was_reset[i] = 1;
        return;
      }
      out[i] = envs_[i]->Step(actions[i]);
      pending_reset_[i] = out[i].terminated || out[i].truncated;
    });
    for (int i = 0; i < n_; ++i) (*reset)[i] = was_reset[i];
    return out;
  }

 private:
  policy::Map ResetOne(int i, const std::string& options) {
    std::string o = options;
    const core::Json j = core::Json::parse(options);
    if (j.contains("index")) throw InputError("reset options: a vector env sets \"index\" itself");
    core::Json with = j;
    if (!j.contains("episode")) with["index"] = next_index_[i];
    next_index_[i] += n_;
    pending_reset_[i] = false;
    return envs_[i]->Reset(seed_[i], with.dump());
  }

  // f(i) for every environment on its thread; the first error (by index) is thrown after all ran.
  void Run(const std::function<void(int)>& f) {
    std::vector<std::string> errors(n_);
    const int t = static_cast<int>(workers_.size());
    for (int k = 0; k < t; ++k) {
      workers_[k]->Post([&, k] {
        for (int i = k; i < n_; i += t) {
          try {
            f(i);
          } catch (const std::exception& e) {
            errors[i] = e.what();
          }
        }
      });
    }
    for (auto& w : workers_) w->Wait();
    for (int i = 0; i < n_; ++i) {
      if (!errors[i].empty()) throw InputError("env " + std::to_string(i) + ": " + errors[i]);
    }
  }

  int n_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<std::unique_ptr<SimEnv>> envs_;
  std::vector<int> next_index_;
  std::vector<uint64_t> seed_;
  std::vector<bool> pending_reset_;
};

EnvConfig MakeConfig(const std::string& task, bool front, bool wrist,
                     std::optional<std::vector<std::string>> cues, int width, int height,
                     bool privileged, bool cameras,
                     std::optional<std::vector<std::string>> observation_keys, int max_steps,
                     bool stop_at_success) {
  EnvConfig c;
  c.task = task;
  c.front = front;
  c.wrist = wrist;
  c.cues = std::move(cues);
  c.width = width;
  c.height = height;
  c.privileged = privileged;
  c.cameras = cameras;
  c.observation_keys = std::move(observation_keys);
  c.max_steps = max_steps;
  c.stop_at_success = stop_at_success;
  return c;
}

#define AXB_ENV_ARGS                                                                          \
  py::arg("task"), py::arg("front") = true, py::arg("wrist") = true, py::arg("cues") = py::none(), \
      py::arg("width") = 0, py::arg("height") = 0, py::arg("privileged") = false,               \
      py::arg("cameras") = true, py::arg("observation_keys") = py::none(),                      \
      py::arg("max_steps") = -1, py::arg("stop_at_success") = true

}  // namespace

void BindEnv(py::module_& m) {
  py::class_<SimEnv>(m, "Env", "One episode environment (axisbench.make wraps it)")
      .def(py::init([](const std::string& task, bool front, bool wrist,
                       std::optional<std::vector<std::string>> cues, int width, int height,
                       bool privileged, bool cameras,
                       std::optional<std::vector<std::string>> keys, int max_steps, bool stop) {
             const EnvConfig c = MakeConfig(task, front, wrist, std::move(cues), width, height,
                                            privileged, cameras, std::move(keys), max_steps, stop);
             py::gil_scoped_release release;
             return std::make_unique<SimEnv>(c);
           }),
           AXB_ENV_ARGS)
      .def("reset",
           [](SimEnv& e, uint64_t seed, const std::string& options) {
             policy::Map obs;
             {
               py::gil_scoped_release release;
               obs = e.Reset(seed, options);
             }
             return ToPython(obs);
           },
           py::arg("seed"), py::arg("options") = "{}")
      .def("step",
           [](SimEnv& e, py::handle action) {
             const policy::Action a = ActionFromPython(action, "action");
             StepResult r;
             {
               py::gil_scoped_release release;
               r = e.Step(a);
             }
             return StepTuple(std::move(r));
           })
      .def("stats", &Stats)
      .def_property_readonly("started", &SimEnv::started)
      .def_property_readonly("ended", &SimEnv::ended)
      .def_property_readonly("task_name", [](const SimEnv& e) { return e.task().name; })
      .def_property_readonly("instruction", [](const SimEnv& e) { return e.task().instruction; })
      .def_property_readonly("max_steps", &SimEnv::max_steps)
      .def_property_readonly("control_hz", [](const SimEnv& e) { return e.task().physics.control_hz; })
      .def_property_readonly("stage_names", [](const SimEnv& e) { return e.stages().Names(); })
      .def_property_readonly("furthest_stage", &SimEnv::furthest_stage)
      .def_property_readonly("observation_keys", &SimEnv::ObservationKeys)
      .def_property_readonly("cue_names",
                             [](const SimEnv& e) {
                               std::vector<std::string> names;
                               const auto& c = e.observation_config();
                               if (!c.cues) return names;
                               for (const auto& s : c.cue_list.value_or(e.task().cues)) names.push_back(s.name);
                               return names;
                             })
      .def("state",
           [](const SimEnv& e) {
             const std::vector<double> s = e.State();
             py::array_t<double> out(static_cast<py::ssize_t>(s.size()));
             std::memcpy(out.mutable_data(), s.data(), s.size() * sizeof(double));
             return out;
           })
      .def("cue_inputs",
           [](const SimEnv& e, const std::string& view) {
             const SimEnv::CueView v = e.CueInputsOf(view);
             py::dict d;
             d["K"] = Matrix(v.camera.intrinsics.K());
             d["T_cw"] = Matrix(v.camera.T_cw());
             d["X_WC"] = Matrix(v.camera.X_WC.matrix());
             d["width"] = v.camera.intrinsics.width;
             d["height"] = v.camera.intrinsics.height;
             d["tcp_pose"] = Matrix(v.X_W_tcp.matrix());
             d["gripper"] = v.gripper_opening;
             d["rgb"] = v.rgb.width > 0 ? py::object(ImageToNumpy(v.rgb)) : py::none();
             if (!v.depth.empty()) {
               py::array_t<float> depth({v.camera.intrinsics.height, v.camera.intrinsics.width});
               std::memcpy(depth.mutable_data(), v.depth.data(), v.depth.size() * sizeof(float));
               d["depth"] = depth;
             } else {
               d["depth"] = py::none();
             }
             py::array_t<double> hist({static_cast<py::ssize_t>(v.tcp_history.size()), py::ssize_t{3}});
             auto h = hist.mutable_unchecked<2>();
             for (size_t i = 0; i < v.tcp_history.size(); ++i) {
               for (int k = 0; k < 3; ++k) h(i, k) = v.tcp_history[i][k];
             }
             d["history"] = hist;
             return d;
           },
           py::arg("view"))
      .def("render_front", [](SimEnv& e) {
        core::Image img;
        {
          py::gil_scoped_release release;
          img = e.RenderFront();
        }
        return ImageToNumpy(img);
      });

  py::class_<VectorEnv>(m, "VectorEnv", "N environments stepped on C++ threads")
      .def(py::init([](const std::string& task, int num_envs, int threads, bool front, bool wrist,
                       std::optional<std::vector<std::string>> cues, int width, int height,
                       bool privileged, bool cameras,
                       std::optional<std::vector<std::string>> keys, int max_steps, bool stop) {
             const EnvConfig c = MakeConfig(task, front, wrist, std::move(cues), width, height,
                                            privileged, cameras, std::move(keys), max_steps, stop);
             py::gil_scoped_release release;
             return std::make_unique<VectorEnv>(c, num_envs, threads);
           }),
           py::arg("task"), py::arg("num_envs"), py::arg("threads") = 1, py::arg("front") = true,
           py::arg("wrist") = true, py::arg("cues") = py::none(), py::arg("width") = 0,
           py::arg("height") = 0, py::arg("privileged") = false, py::arg("cameras") = true,
           py::arg("observation_keys") = py::none(), py::arg("max_steps") = -1,
           py::arg("stop_at_success") = true)
      .def_property_readonly("num_envs", &VectorEnv::size)
      .def("env", &VectorEnv::env, py::return_value_policy::reference_internal)
      .def("reset",
           [](VectorEnv& v, uint64_t seed, const std::string& options) {
             std::vector<policy::Map> obs;
             {
               py::gil_scoped_release release;
               obs = v.Reset(seed, options);
             }
             py::list out;
             for (const auto& o : obs) out.append(ToPython(o));
             return out;
           },
           py::arg("seed"), py::arg("options") = "{}")
      .def("step", [](VectorEnv& v, py::handle actions) {
        const py::array_t<double, py::array::c_style | py::array::forcecast> a =
            py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(actions);
        if (!a || a.ndim() != 2 || a.shape(0) != v.size() || a.shape(1) != policy::kActionDim) {
          throw InputError("actions: expected shape (" + std::to_string(v.size()) + ", 7)");
        }
        std::vector<policy::Action> rows(static_cast<size_t>(v.size()));
        for (int i = 0; i < v.size(); ++i) {
          rows[i] = ActionFromPython(py::array_t<double>(7, a.data(i, 0)),
                                     "actions[" + std::to_string(i) + "]");
        }
        std::vector<StepResult> r;
        std::vector<bool> reset;
        {
          py::gil_scoped_release release;
          r = v.Step(rows, &reset);
        }
        py::list out;
        for (int i = 0; i < v.size(); ++i) {
          py::tuple t = StepTuple(std::move(r[i]));
          out.append(py::make_tuple(t[0], t[1], t[2], t[3], bool(reset[i])));
        }
        return out;
      });
}

}  // namespace axisbench::python
