#pragma once
// Policy message values (policy::Value) to and from Python objects: maps to dicts, ndarrays to
// numpy arrays (copied), and a policy's Python reply to an action chunk. Private to src/python.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "axisbench/core/image.hpp"
#include "axisbench/policy/policy.hpp"

namespace axisbench::python {

namespace py = pybind11;

py::object ToPython(const policy::Value& value);
py::dict ToPython(const policy::Map& map);
// A Python value (None, bool, int, float, str, bytes, list, tuple, dict with str keys, numpy
// array) as a policy value. Throws InputError naming `where` and the type it cannot carry.
policy::Value FromPython(py::handle obj, const std::string& where);
// H x W x 3 uint8.
py::array ImageToNumpy(const core::Image& image);

// A Python policy's answer: an array of shape (7,) or (H, 7), or a dict holding "actions"
// (other keys kept as extra), as a policy server's reply is read (policy::ParseActionChunk).
// Throws InputError "<where>: ..." naming the bad type or shape.
policy::ActionChunk ChunkFromPython(py::handle reply, const std::string& where);
// One action of shape (7,), finite. Throws InputError "<where>: ..." for any other.
policy::Action ActionFromPython(py::handle action, const std::string& where);

}  // namespace axisbench::python
