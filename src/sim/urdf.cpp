#include "axisbench/sim/urdf.hpp"

#include <console_bridge/console.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <urdf_parser/urdf_parser.h>

#include "axisbench/core/error.hpp"

namespace axisbench::sim {
namespace {

// Collects urdfdom's log messages so that a parse failure can say why.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      messages_ += (messages_.empty() ? "" : "; ") + text;
    }
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

class ScopedCapture {
 public:
  ScopedCapture() { console_bridge::useOutputHandler(&handler_); }
  ~ScopedCapture() { console_bridge::restorePreviousOutputHandler(); }
  const std::string& messages() const { return handler_.messages(); }

 private:
  CaptureHandler handler_;
};

core::Pose ToPose(const urdf::Pose& p) {
  core::Pose X = core::Pose::Identity();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return X;
}

std::filesystem::path ResolveMesh(const std::string& filename,
                                  const std::filesystem::path& base_dir) {
  std::string f = filename;
  for (const std::string prefix : {"file://", "package://"}) {
    if (f.rfind(prefix, 0) == 0) f = f.substr(prefix.size());
  }
  std::filesystem::path p(f);
  return p.is_absolute() ? p : base_dir / p;
}

Geometry ToGeometry(const urdf::GeometrySharedPtr& g, const std::string& where,
                    const std::string& source, const std::filesystem::path& base_dir) {
  if (!g) throw InputError(source + ": " + where + ": missing <geometry>");
  Geometry out;
  switch (g->type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*g);
      out.kind = core::ShapeKind::kBox;
      out.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(*g);
      out.kind = core::ShapeKind::kCylinder;
      out.size = Eigen::Vector3d(c.radius, c.radius, c.length);
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(*g);
      out.kind = core::ShapeKind::kSphere;
      out.size = Eigen::Vector3d::Constant(s.radius);
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(*g);
      out.kind = core::ShapeKind::kMesh;
      const auto path = ResolveMesh(m.filename, base_dir);
      if (!std::filesystem::exists(path)) {
        throw InputError(source + ": " + where + ": <mesh filename=\"" + m.filename +
                         "\">: file not found (" + path.string() + ")");
      }
      out.mesh_path = path.string();
      out.mesh_scale = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
      break;
    }
  }
  if (out.kind != core::ShapeKind::kMesh && !(out.size.minCoeff() > 0.0)) {
    throw InputError(source + ": " + where + ": geometry dimensions must be positive");
  }
  return out;
}

JointType ToJointType(const urdf::Joint& j, const std::string& source) {
  switch (j.type) {
    case urdf::Joint::FIXED: return JointType::kFixed;
    case urdf::Joint::REVOLUTE: return JointType::kRevolute;
    case urdf::Joint::CONTINUOUS: return JointType::kContinuous;
    case urdf::Joint::PRISMATIC: return JointType::kPrismatic;
    default:
      throw InputError(source + ": <joint name=\"" + j.name +
                       "\">: joint type not supported (fixed, revolute, continuous, prismatic)");
  }
}

}  // namespace

int RobotModel::LinkIndex(const std::string& link_name) const {
  for (size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == link_name) return static_cast<int>(i);
  }
  throw InputError(source.string() + ": robot '" + name + "' has no link '" + link_name + "'");
}

int RobotModel::JointIndex(const std::string& joint_name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == joint_name) return static_cast<int>(i);
  }
  throw InputError(source.string() + ": robot '" + name + "' has no joint '" + joint_name + "'");
}

RobotModel ParseUrdf(const std::string& xml, const std::string& source,
                     const std::filesystem::path& base_dir) {
  urdf::ModelInterfaceSharedPtr model;
  {
    ScopedCapture capture;
    model = urdf::parseURDF(xml);
    if (!model) {
      throw InputError(source + ": invalid URDF: " +
                       (capture.messages().empty() ? "parse failed" : capture.messages()));
    }
  }
  RobotModel out;
  out.name = model->getName();
  out.source = source;

  // Depth-first from the root so that parents precede children.
  std::function<void(const urdf::LinkConstSharedPtr&, int)> visit =
      [&](const urdf::LinkConstSharedPtr& link, int parent_joint) {
        Link l;
        l.name = link->name;
        l.parent_joint = parent_joint;
        const std::string where = "<link name=\"" + link->name + "\">";
        if (link->inertial) {
          l.inertial.mass = link->inertial->mass;
          l.inertial.X_LI = ToPose(link->inertial->origin);
          const auto& in = *link->inertial;
          l.inertial.inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz,
              in.izz;
          if (!(l.inertial.mass >= 0.0)) {
            throw InputError(source + ": " + where + ": <mass> must be non-negative");
          }
        }
        for (const auto& v : link->visual_array) {
          VisualElement ve;
          ve.geometry = ToGeometry(v->geometry, where + " <visual>", source, base_dir);
          ve.X_LG = ToPose(v->origin);
          if (v->material) {
            const auto& c = v->material->color;
            ve.rgba = Eigen::Vector4f(c.r, c.g, c.b, c.a);
          }
          l.visuals.push_back(ve);
        }
        for (const auto& c : link->collision_array) {
          CollisionElement ce;
          ce.geometry = ToGeometry(c->geometry, where + " <collision>", source, base_dir);
          ce.X_LG = ToPose(c->origin);
          l.collisions.push_back(ce);
        }
        const int link_index = static_cast<int>(out.links.size());
        out.links.push_back(std::move(l));
        for (const auto& jp : link->child_joints) {
          const urdf::Joint& uj = *jp;
          const std::string jwhere = "<joint name=\"" + uj.name + "\">";
          Joint j;
          j.name = uj.name;
          j.type = ToJointType(uj, source);
          j.parent_link = link_index;
          j.X_PJ = ToPose(uj.parent_to_joint_origin_transform);
          if (j.movable()) {
            Eigen::Vector3d axis(uj.axis.x, uj.axis.y, uj.axis.z);
            if (axis.norm() < 1e-9) throw InputError(source + ": " + jwhere + ": zero <axis>");
            j.axis = axis.normalized();
          }
          if (j.type == JointType::kContinuous) {
            j.lower = -std::numeric_limits<double>::infinity();
            j.upper = std::numeric_limits<double>::infinity();
          }
          if (uj.limits) {
            j.effort = uj.limits->effort;
            j.velocity = uj.limits->velocity;
            if (j.type != JointType::kContinuous) {
              j.lower = uj.limits->lower;
              j.upper = uj.limits->upper;
            }
          }
          if (j.type == JointType::kRevolute || j.type == JointType::kPrismatic) {
            if (!uj.limits) throw InputError(source + ": " + jwhere + ": missing <limit>");
            if (j.lower > j.upper) {
              std::ostringstream s;
              s << source << ": " << jwhere << ": <limit> lower " << j.lower << " > upper "
                << j.upper;
              throw InputError(s.str());
            }
          }
          if (j.movable() && !(j.effort > 0.0)) {
            throw InputError(source + ": " + jwhere + ": <limit effort> must be positive");
          }
          const int joint_index = static_cast<int>(out.joints.size());
          out.joints.push_back(j);
          const auto child = model->getLink(uj.child_link_name);
          out.joints[joint_index].child_link = static_cast<int>(out.links.size());
          visit(child, joint_index);
        }
      };
  visit(model->getRoot(), -1);

  // Mimic references are resolved once every joint exists.
  std::function<void(const urdf::LinkConstSharedPtr&)> mimics =
      [&](const urdf::LinkConstSharedPtr& link) {
        for (const auto& jp : link->child_joints) {
          if (jp->mimic) {
            Joint& j = out.joints[out.JointIndex(jp->name)];
            Mimic m;
            m.multiplier = jp->mimic->multiplier;
            m.offset = jp->mimic->offset;
            for (size_t i = 0; i < out.joints.size(); ++i) {
              if (out.joints[i].name == jp->mimic->joint_name) m.joint = static_cast<int>(i);
            }
            if (m.joint < 0 || !out.joints[m.joint].movable()) {
              throw InputError(source + ": <joint name=\"" + jp->name + "\"> <mimic joint=\"" +
                               jp->mimic->joint_name + "\">: no such movable joint");
            }
            j.mimic = m;
          }
          mimics(model->getLink(jp->child_link_name));
        }
      };
  mimics(model->getRoot());

  for (const Joint& j : out.joints) {
    const Link& child = out.links[j.child_link];
    if (j.movable() && !(child.inertial.mass > 0.0)) {
      throw InputError(source + ": <link name=\"" + child.name +
                       "\">: a link moved by a joint needs a positive <mass>");
    }
  }
  return out;
}

namespace {
std::mutex parse_count_mutex;
std::map<std::string, int>& ParseCounts() {
  static std::map<std::string, int> counts;
  return counts;
}
}  // namespace

int UrdfParseCount(const std::filesystem::path& path) {
  const std::lock_guard<std::mutex> lock(parse_count_mutex);
  const auto it = ParseCounts().find(path.lexically_normal().string());
  return it == ParseCounts().end() ? 0 : it->second;
}

RobotModel LoadUrdf(const std::filesystem::path& path) {
  {
    const std::lock_guard<std::mutex> lock(parse_count_mutex);
    ++ParseCounts()[path.lexically_normal().string()];
  }
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open URDF file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  RobotModel model = ParseUrdf(buffer.str(), path.string(), path.parent_path());
  model.source = path;
  return model;
}

}  // namespace axisbench::sim
