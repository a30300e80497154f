// The cue of any type from a camera and a TCP pose (a real robot's camera as well as the
// simulator's), and the UR5e's forward kinematics from joint positions.
#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstring>
#include <memory>
#include <mutex>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/cue/cue.hpp"
#include "axisbench/cue/cue_spec.hpp"
#include "axisbench/sim/kinematics.hpp"
#include "axisbench/sim/urdf.hpp"
#include "axisbench/sim/world.hpp"
#include "convert.hpp"
#include "native.hpp"

namespace axisbench::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

Eigen::MatrixXd MatrixOf(py::handle obj, int rows, int cols, const std::string& name) {
  const Array a = Array::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(0) != rows || a.shape(1) != cols) {
    throw InputError(name + ": expected a " + std::to_string(rows) + "x" + std::to_string(cols) +
                     " array of numbers");
  }
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) m(i, j) = *a.data(i, j);
  }
  if (!m.allFinite()) throw InputError(name + ": holds a non-finite entry");
  return m;
}

core::Pose PoseOf(py::handle obj, const std::string& name) {
  const Eigen::MatrixXd m = MatrixOf(obj, 4, 4, name);
  if (m.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
    throw InputError(name + ": the last row of a pose must be [0, 0, 0, 1]");
  }
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
    throw InputError(name + ": its rotation is not orthonormal (tolerance 1e-6)");
  }
  core::Pose X = core::Pose::Identity();
  X.matrix() = m;
  return X;
}

// A name (a built-in preset) or a cue object (JSON text, as a task's cue list holds it).
cue::CueSpec SpecOf(const std::string& spec) {
  const core::Json j = core::Json::parse(spec);
  if (j.is_string()) {
    const auto s = cue::BuiltinCue(j.get<std::string>());
    if (!s) {
      throw InputError("cue: unknown cue \"" + j.get<std::string>() + "\"; the presets are " +
                       cue::BuiltinCueList() + " (or give a cue object with a \"type\")");
    }
    return *s;
  }
  return cue::ParseCueSpec(core::JsonPath(j, "cue"));
}

const sim::ArmKinematics& Ur5e() {
  static std::once_flag once;
  static std::unique_ptr<sim::RobotModel> model;
  static std::unique_ptr<sim::ArmKinematics> arm;
  std::call_once(once, [] {
    const sim::WorldSpec spec;
    model = std::make_unique<sim::RobotModel>(sim::LoadUrdf(core::ResolveResource(spec.robot_urdf)));
    arm = std::make_unique<sim::ArmKinematics>(*model, spec.control.tcp_link);
  });
  return *arm;
}

}  // namespace

void BindCue(py::module_& m) {
  m.def("cue_names", [] { return cue::BuiltinCueNames(); });
  m.def("cue_format", [](const std::string& spec) {
    return JsonToPython(cue::CueRecordJson(SpecOf(spec)));
  });
  m.def(
      "render_cue",
      [](const std::string& spec_text, py::handle K, py::handle T_cw, py::handle tcp_pose,
         int width, int height, double gripper, py::object depth, py::object rgb,
         py::object history) -> py::object {
        const cue::CueSpec spec = SpecOf(spec_text);
        if (width <= 0 || height <= 0) throw InputError("width and height must be positive");
        if (!(gripper >= 0.0 && gripper <= 1.0)) throw InputError("gripper: must be in [0, 1]");
        const Eigen::MatrixXd k = MatrixOf(K, 3, 3, "K");
        cue::CueInputs in;
        in.camera.intrinsics = {.fx = k(0, 0), .fy = k(1, 1), .cx = k(0, 2), .cy = k(1, 2),
                                .width = width, .height = height};
        if (!(in.camera.intrinsics.fx > 0 && in.camera.intrinsics.fy > 0)) {
          throw InputError("K: focal lengths must be positive");
        }
        in.camera.X_WC = PoseOf(T_cw, "T_cw").inverse(Eigen::Isometry);
        in.X_W_tcp = PoseOf(tcp_pose, "tcp_pose");
        in.gripper_opening = gripper;
        core::Image image;
        std::vector<float> depth_values;
        std::vector<Eigen::Vector3d> trail;
        if (!rgb.is_none()) {
          const auto a = py::array_t<uint8_t, py::array::c_style>::ensure(rgb);
          if (!a || a.ndim() != 3 || a.shape(0) != height || a.shape(1) != width || a.shape(2) != 3) {
            throw InputError("rgb: expected a uint8 array of shape (height, width, 3)");
          }
          image.Resize(width, height);
          std::memcpy(image.data.data(), a.data(), image.data.size());
          in.rgb = &image;
        }
        if (!depth.is_none()) {
          const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(depth);
          if (!a || a.ndim() != 2 || a.shape(0) != height || a.shape(1) != width) {
            throw InputError("depth: expected an array of shape (height, width), metres");
          }
          depth_values.assign(a.data(), a.data() + a.size());
          in.depth = depth_values;
        }
        const Eigen::Vector3d p = in.X_W_tcp.translation();
        if (!history.is_none()) {
          const Array a = Array::ensure(history);
          if (!a || a.ndim() != 2 || a.shape(1) != 3 || a.shape(0) < 1) {
            throw InputError("history: expected an array of shape (N, 3), N >= 1, oldest first");
          }
          for (py::ssize_t i = 0; i < a.shape(0); ++i) {
            trail.emplace_back(*a.data(i, 0), *a.data(i, 1), *a.data(i, 2));
          }
        } else {
          trail.push_back(p);  // the current step only
        }
        in.tcp_history = trail;
        cue::CueOutput out;
        {
          py::gil_scoped_release release;
          cue::ComputeCue(spec, in, &out);
        }
        if (spec.format().dtype == cue::CueDtype::kFloat32) {
          const std::vector<int> shape = out.FrameShape(spec);
          py::array_t<float> values(std::vector<py::ssize_t>(shape.begin(), shape.end()));
          std::memcpy(values.mutable_data(), out.values.data(), out.values.size() * sizeof(float));
          return values;
        }
        return ImageToNumpy(out.image);
      },
      py::arg("cue"), py::arg("K"), py::arg("T_cw"), py::arg("tcp_pose"), py::arg("width"),
      py::arg("height"), py::arg("gripper") = 1.0, py::arg("depth") = py::none(),
      py::arg("rgb") = py::none(), py::arg("history") = py::none());

  m.def(
      "tcp_pose",
      [](py::handle q) {
        const sim::ArmKinematics& arm = Ur5e();
        const Array a = Array::ensure(q);
        if (!a || a.ndim() != 1 || a.shape(0) != arm.dof()) {
          throw InputError("q: expected " + std::to_string(arm.dof()) + " joint positions (rad)");
        }
        Eigen::VectorXd v(arm.dof());
        for (int i = 0; i < arm.dof(); ++i) v[i] = *a.data(i);
        if (!v.allFinite()) throw InputError("q: holds a non-finite entry");
        const Eigen::Matrix4d X = arm.Fk(v).matrix();
        py::array_t<double> out({4, 4});
        auto r = out.mutable_unchecked<2>();
        for (int i = 0; i < 4; ++i) {
          for (int j = 0; j < 4; ++j) r(i, j) = X(i, j);
        }
        return out;
      },
      py::arg("q"));
}

}  // namespace axisbench::python
