#include "convert.hpp"

#include <cmath>
#include <cstring>

#include "axisbench/core/error.hpp"

namespace axisbench::python {
namespace {

std::string TypeName(py::handle obj) { return py::str(py::type::of(obj).attr("__name__")); }

}  // namespace

py::object ToPython(const policy::Value& v) {
  using K = policy::Value::Kind;
  switch (v.kind()) {
    case K::kNil: return py::none();
    case K::kBool: return py::bool_(v.AsBool());
    case K::kInt: return py::int_(v.AsInt());
    case K::kFloat: return py::float_(v.AsDouble());
    case K::kString: return py::str(v.AsString());
    case K::kBytes: {
      const auto& b = v.AsBytes();
      return py::bytes(reinterpret_cast<const char*>(b.data()), b.size());
    }
    case K::kArray: {
      py::list l;
      for (const auto& e : v.AsArray()) l.append(ToPython(e));
      return l;
    }
    case K::kMap: return ToPython(v.AsMap());
    case K::kNdArray: {
      const policy::NdArray& a = v.AsNdArray();
      std::vector<py::ssize_t> shape(a.shape.begin(), a.shape.end());
      py::array out(py::dtype(a.dtype), shape);
      std::memcpy(out.mutable_data(), a.data.data(), a.data.size());
      return out;
    }
  }
  throw InternalError("ToPython: unknown value kind");
}

py::dict ToPython(const policy::Map& map) {
  py::dict d;
  for (const auto& [k, v] : map) d[py::str(k)] = ToPython(v);
  return d;
}

py::array ImageToNumpy(const core::Image& image) {
  py::array_t<uint8_t> out({image.height, image.width, 3});
  std::memcpy(out.mutable_data(), image.data.data(), image.data.size());
  return out;
}

policy::Value FromPython(py::handle obj, const std::string& where) {
  if (obj.is_none()) return {};
  if (py::isinstance<py::bool_>(obj)) return obj.cast<bool>();
  if (py::isinstance<py::int_>(obj)) return obj.cast<int64_t>();
  if (py::isinstance<py::float_>(obj)) return obj.cast<double>();
  if (py::isinstance<py::str>(obj)) return obj.cast<std::string>();
  if (py::isinstance<py::bytes>(obj)) {
    const std::string s = obj.cast<std::string>();
    return policy::Bytes(s.begin(), s.end());
  }
  if (py::isinstance<py::dict>(obj)) {
    policy::Map m;
    for (auto [k, e] : obj.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k)) throw InputError(where + ": a dict key is not a str");
      const std::string key = k.cast<std::string>();
      m[key] = FromPython(e, where + "[\"" + key + "\"]");
    }
    return m;
  }
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    policy::Array a;
    size_t i = 0;
    for (auto e : obj) a.push_back(FromPython(e, where + "[" + std::to_string(i++) + "]"));
    return a;
  }
  if (py::isinstance<py::array>(obj)) {
    const py::array arr = py::array::ensure(obj, py::array::c_style);
    policy::NdArray nd;
    const py::dtype dt = arr.dtype();
    const char kind = dt.kind();
    const std::string order = dt.itemsize() == 1 ? "|" : "<";
    nd.dtype = order + std::string(1, kind == 'b' ? 'b' : kind) + std::to_string(dt.itemsize());
    for (py::ssize_t k = 0; k < arr.ndim(); ++k) nd.shape.push_back(arr.shape(k));
    const auto* p = static_cast<const uint8_t*>(arr.data());
    nd.data.assign(p, p + arr.nbytes());
    nd.Validate(where);
    return nd;
  }
  if (py::hasattr(obj, "item") && py::hasattr(obj, "dtype")) {  // a numpy scalar
    return FromPython(obj.attr("item")(), where);
  }
  throw InputError(where + ": a " + TypeName(obj) + " cannot be sent");
}

namespace {

// The rows of an (H, 7) or (7,) array of numbers.
std::vector<policy::Action> ActionRows(py::handle obj, const std::string& where) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a) throw InputError(where + ": expected an array of numbers, got a " + TypeName(obj));
  std::string shape = "[";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) {
    if (k) shape += ",";
    shape += std::to_string(a.shape(k));
  }
  shape += "]";
  const bool one = a.ndim() == 1 && a.shape(0) == policy::kActionDim;
  const bool chunk = a.ndim() == 2 && a.shape(0) >= 1 && a.shape(1) == policy::kActionDim;
  if (!one && !chunk) {
    throw InputError(where + ": expected shape (7,) or (H,7) with H >= 1, got " + shape);
  }
  std::vector<policy::Action> rows(one ? 1 : static_cast<size_t>(a.shape(0)));
  std::memcpy(rows.data(), a.data(), rows.size() * sizeof(policy::Action));
  return rows;
}

}  // namespace

policy::ActionChunk ChunkFromPython(py::handle reply, const std::string& where) {
  policy::ActionChunk chunk;
  if (py::isinstance<py::dict>(reply)) {
    const py::dict d = reply.cast<py::dict>();
    if (!d.contains("actions")) throw InputError(where + ": no \"actions\" in the reply");
    for (auto [k, v] : d) {
      const std::string key = py::str(k);
      if (key == "actions") {
        chunk.actions = ActionRows(v, where + ": actions");
      } else {
        chunk.extra[key] = FromPython(v, where + ": " + key);
      }
    }
    return chunk;
  }
  chunk.actions = ActionRows(reply, where + ": actions");
  return chunk;
}

policy::Action ActionFromPython(py::handle action, const std::string& where) {
  if (action.is_none() || py::isinstance<py::str>(action) || py::isinstance<py::bytes>(action) ||
      py::isinstance<py::dict>(action)) {
    throw InputError(where + ": expected 7 numbers, got a " + TypeName(action));
  }
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(action);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a) throw InputError(where + ": expected 7 numbers, got a " + TypeName(action));
  if (a.ndim() != 1 || a.shape(0) != policy::kActionDim) {
    std::string shape = "(";
    for (py::ssize_t k = 0; k < a.ndim(); ++k) {
      if (k) shape += ", ";
      shape += std::to_string(a.shape(k));
    }
    shape += a.ndim() == 1 ? ",)" : ")";
    throw InputError(where + ": expected shape (7,), got " + shape);
  }
  policy::Action out;
  std::memcpy(out.data(), a.data(), sizeof out);
  for (int k = 0; k < policy::kActionDim; ++k) {
    if (!std::isfinite(out[k])) {
      throw InputError(where + "[" + std::to_string(k) + "] is " +
                       (std::isnan(out[k]) ? "NaN" : "infinite"));
    }
  }
  return out;
}

}  // namespace axisbench::python
