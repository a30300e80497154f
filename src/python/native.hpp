#pragma once
// The parts of the axisbench._native module, each bound in its own file (module.cpp calls them).
// Private to src/python.

#include <pybind11/pybind11.h>

#include <string>

#include "axisbench/core/json.hpp"

namespace axisbench::python {

void BindEnv(pybind11::module_& m);       // env_bind.cpp: Env, VectorEnv
void BindEvaluate(pybind11::module_& m);  // evaluate_bind.cpp: evaluate, suite_run
void BindCue(pybind11::module_& m);       // cue_bind.cpp: render_cue, tcp_pose, cue names

// JSON to Python (through the json module: the records' own text, numbers as written).
pybind11::object JsonToPython(const core::Json& j);

}  // namespace axisbench::python
