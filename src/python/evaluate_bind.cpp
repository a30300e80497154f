// evaluate and suite_run: the evaluator's own runs (rollout::RunEvaluation, suite::RunSuite,
// their records, report.json and scorecard) with a Python callable as the policy, asked in
// this process (EvalOptions::in_this_process: no fork, no socket).
#include <nlohmann/json.hpp>
#include <pybind11/stl.h>

#include <filesystem>
#include <memory>
#include <stdexcept>

#include "axisbench/core/error.hpp"
#include "axisbench/rollout/evaluate.hpp"
#include "axisbench/score/report.hpp"
#include "axisbench/suite/run.hpp"
#include "convert.hpp"
#include "native.hpp"

namespace axisbench::python {
namespace {

// Thrown when the policy was interrupted (Ctrl-C: KeyboardInterrupt, or SystemExit): not an
// axisbench::Error, so no episode records it and the run stops (RunPlan reports it); the
// binding then raises KeyboardInterrupt in Python once the run has written what it finished.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted in the Python policy (KeyboardInterrupt)") {}
};

// Whether a Python exception stops the run rather than failing its episode.
bool StopsTheRun(const py::error_already_set& e) {
  return e.matches(PyExc_KeyboardInterrupt) || e.matches(PyExc_SystemExit);
}

// A Python callable as a policy: policy(obs) -> actions, or with a batch above one
// policy([obs, ...]) -> [actions, ...]. Actions as a served policy's reply: (7,) or (H, 7), or a
// dict holding "actions". The callable's reset() (if it has one) runs before each episode of an
// unbatched run, as the command resets a policy; its metadata() (if it has one) is recorded as a
// server's metadata frame. A Python exception fails the episode, its message the episode's error.
class PythonPolicy : public policy::Policy {
 public:
  // `callable` is borrowed: the caller's reference keeps it alive while the run lasts.
  PythonPolicy(PyObject* callable, bool batched, std::shared_ptr<bool> interrupted)
      : batched_(batched), interrupted_(std::move(interrupted)) {
    py::gil_scoped_acquire gil;
    callable_ = py::reinterpret_borrow<py::object>(callable);
    metadata_["policy"] = py::hasattr(callable_, "name")
                              ? std::string(py::str(callable_.attr("name")))
                              : std::string(py::str(py::type::of(callable_).attr("__name__")));
    metadata_["server"] = "axisbench Python module (in process)";
    // A policy that describes itself (axisbench.serve's metadata()) is recorded as a server's.
    if (py::hasattr(callable_, "metadata")) {
      const policy::Value m = FromPython(callable_.attr("metadata")(), "python policy metadata()");
      if (!m.is_map()) throw InputError("python policy metadata(): expected a dict");
      for (const auto& [k, v] : m.AsMap()) metadata_[k] = v;
    }
  }
  ~PythonPolicy() override {
    py::gil_scoped_acquire gil;
    callable_ = py::object();
  }

  policy::ActionChunk Act(const policy::Observation& observation) override {
    py::gil_scoped_acquire gil;
    try {
      py::object reply = callable_(ToPython(observation));
      return ChunkFromPython(reply, "python policy reply");
    } catch (py::error_already_set& e) {
      Stop(e);
      throw Error("python policy: " + std::string(e.what()));
    }
  }

  void Reset() override {
    py::gil_scoped_acquire gil;
    try {
      if (py::hasattr(callable_, "reset")) callable_.attr("reset")();
    } catch (py::error_already_set& e) {
      Stop(e);
      throw Error("python policy reset: " + std::string(e.what()));
    }
  }

  void Submit(std::vector<policy::Observation> observations) override {
    if (!batched_) return Policy::Submit(std::move(observations));
    replies_.assign(observations.size(), {});
    py::gil_scoped_acquire gil;
    try {
      py::list batch;
      for (const auto& o : observations) batch.append(ToPython(o));
      py::object out = callable_(batch);
      py::list answers;
      try {
        answers = py::list(out);
      } catch (py::error_already_set&) {
        throw InputError("python policy: a batch's reply is not a sequence");
      }
      if (answers.size() != observations.size()) {
        throw InputError("python policy: " + std::to_string(observations.size()) +
                         " observations, " + std::to_string(answers.size()) + " replies");
      }
      for (size_t i = 0; i < answers.size(); ++i) {
        try {
          replies_[i].chunk = ChunkFromPython(answers[i], "python policy reply " + std::to_string(i));
        } catch (const Error& e) {
          replies_[i].error = e.what();
        }
      }
    } catch (py::error_already_set& e) {
      Stop(e);
      for (auto& r : replies_) r.error = "python policy: " + std::string(e.what());
    } catch (const Error& e) {
      for (auto& r : replies_) r.error = e.what();
    }
  }

  std::vector<policy::BatchReply> Collect() override {
    if (!batched_) return Policy::Collect();
    return std::move(replies_);
  }

  const policy::Map& metadata() const override { return metadata_; }

 private:
  void Stop(const py::error_already_set& e) {
    if (!StopsTheRun(e)) return;
    *interrupted_ = true;
    throw Interrupted();
  }

  py::object callable_;
  bool batched_;
  std::shared_ptr<bool> interrupted_;
  policy::Map metadata_;
  std::vector<policy::BatchReply> replies_;
};

rollout::EvalOptions Options(py::object policy, const std::string& out, int batch,
                             const std::string& shard, int limit, bool progress,
                             const std::shared_ptr<bool>& interrupted) {
  if (!PyCallable_Check(policy.ptr())) throw InputError("policy: expected a callable");
  rollout::EvalOptions o;
  o.out = out;
  o.batch = batch;
  o.shard = rollout::ParseShard(shard);
  o.limit = limit;
  o.progress = progress;
  o.in_this_process = true;
  const bool batched = batch > 1;
  // A raw pointer: the options are copied where the GIL is released (a py::object copy would
  // touch its reference count without it); `policy` outlives the run (the caller holds it).
  PyObject* callable = policy.ptr();
  o.in_process_policy = [callable, batched, interrupted]() -> std::unique_ptr<policy::Policy> {
    return std::make_unique<PythonPolicy>(callable, batched, interrupted);
  };
  return o;
}

// Runs `run` with the GIL released; an interruption in the policy comes back as
// KeyboardInterrupt (after the run recorded what it finished), anything else as it was thrown.
template <typename F>
auto RunReleased(const std::shared_ptr<bool>& interrupted, F&& run) {
  try {
    py::gil_scoped_release release;
    return run();
  } catch (const std::exception&) {
    if (!*interrupted) throw;
  }
  PyErr_SetNone(PyExc_KeyboardInterrupt);
  throw py::error_already_set();
}

}  // namespace

void BindEvaluate(py::module_& m) {
  m.def(
      "evaluate",
      [](py::object policy, const std::string& task, const std::string& sweep,
         const std::string& out, bool privileged, std::optional<std::vector<std::string>> cues,
         int batch, const std::string& shard, int limit, bool progress) {
        const auto interrupted = std::make_shared<bool>(false);
        rollout::EvalOptions o = Options(policy, out, batch, shard, limit, progress, interrupted);
        o.task = task;
        o.sweep = sweep;
        o.privileged = privileged;
        o.cues = std::move(cues);
        const rollout::EvalSummary s = RunReleased(interrupted, [&] {
          // As `axisbench eval` writes its report (src/app/cmd_eval.cpp).
          return rollout::RunEvaluation(o, [&](const task::TaskSpec& t) {
            score::WriteReport({o.out}, o.out, &t);
          });
        });
        py::dict d;
        d["total"] = s.total;
        d["already_done"] = s.already_done;
        d["ran"] = s.ran;
        d["successes"] = s.successes;
        d["errors"] = s.errors;
        return d;
      },
      py::arg("policy"), py::arg("task"), py::arg("sweep"), py::arg("out"),
      py::arg("privileged") = false, py::arg("cues") = py::none(), py::arg("batch") = 1,
      py::arg("shard") = "0/1", py::arg("limit") = -1, py::arg("progress") = false);

  m.def(
      "suite_run",
      [](py::object policy, const std::string& suite_file, const std::string& out,
         std::vector<std::string> axes, int batch, const std::string& shard, bool progress,
         bool strict_fingerprints) {
        const auto interrupted = std::make_shared<bool>(false);
        suite::SuiteRunOptions o;
        o.eval = Options(policy, out, batch, shard, -1, progress, interrupted);
        o.axes = std::move(axes);
        o.strict_fingerprints = strict_fingerprints;
        const suite::SuiteRunSummary s =
            RunReleased(interrupted, [&] { return suite::RunSuite(suite_file, o); });
        py::dict d;
        d["total"] = s.total;
        d["already_done"] = s.already_done;
        d["ran"] = s.ran;
        d["errors"] = s.errors;
        d["successes"] = s.successes;
        d["official"] = s.official;
        d["unofficial_reasons"] = s.unofficial_reasons;
        return d;
      },
      py::arg("policy"), py::arg("suite"), py::arg("out"), py::arg("axes") = std::vector<std::string>{},
      py::arg("batch") = 1, py::arg("shard") = "0/1", py::arg("progress") = false,
      py::arg("strict_fingerprints") = false);
}

}  // namespace axisbench::python
