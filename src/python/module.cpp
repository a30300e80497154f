// axisbench._native: the harness's C++ as a Python module (python/axisbench loads it).
// axisbench::InputError reaches Python as axisbench.InputError (an axisbench.Error and a
// ValueError), any other axisbench::Error as axisbench.Error (a RuntimeError): the message names
// what is at fault.
#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "native.hpp"

namespace py = pybind11;

namespace axisbench::python {

py::object JsonToPython(const core::Json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

}  // namespace axisbench::python

PYBIND11_MODULE(_native, m) {
  m.doc() = "axisbench's C++ harness: environments, evaluation, cues (see the axisbench package)";
  // Registered base first: pybind11 tries the most recently registered translator first.
  static py::exception<axisbench::Error> error(m, "Error", PyExc_RuntimeError);
  // InputError is an Error (as in C++) and a ValueError (what Python code catches for bad input).
  static py::exception<axisbench::InputError> input_error(
      m, "InputError", py::make_tuple(error, py::handle(PyExc_ValueError)));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const axisbench::InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const axisbench::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });
  m.def("version", [] { return axisbench::core::Version(); });
  m.def("resource_root", [] { return axisbench::core::ResourceRoot().string(); });
  axisbench::python::BindEnv(m);
  axisbench::python::BindEvaluate(m);
  axisbench::python::BindCue(m);
}
