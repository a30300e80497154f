#include "axisbench/task/task_spec.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/sim/urdf.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::task {
namespace {

using core::Json;
using core::JsonPath;

// Plausibility bounds of the loader (values outside are typos, not experiments).
constexpr double kMaxObjectSize = 1.0;       // m, any size component
constexpr double kMaxMass = 50.0;            // kg
constexpr double kMaxFriction = 10.0;        // Coulomb coefficient
constexpr double kMaxRollingFriction = 0.1;  // m
constexpr double kMaxHeight = 2.0;           // m, heights and distances above the table
constexpr double kMaxStep = 0.2;             // m per control step
constexpr int kMaxSteps = 100000;            // control steps
constexpr double kMaxCameraDistance = 10.0;  // m
constexpr int kMaxImageSide = 4096;          // pixels

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

template <int N>
Eigen::Matrix<double, N, 1> Vec(const JsonPath& j, double min, double max) {
  if (!j.value().is_array() || static_cast<int>(j.value().size()) != N) {
    j.Fail("expected an array of " + std::to_string(N) + " numbers, got " + j.value().dump());
  }
  Eigen::Matrix<double, N, 1> v;
  for (int k = 0; k < N; ++k) v[k] = j[static_cast<size_t>(k)].Number(min, max);
  return v;
}

template <typename Derived>
Json ToJson(const Eigen::MatrixBase<Derived>& v) {
  Json a = Json::array();
  for (int k = 0; k < v.size(); ++k) a.push_back(static_cast<double>(v[k]));
  return a;
}

std::string Name(const JsonPath& j) {
  const std::string s = j.String();
  if (s.empty()) j.Fail("must not be empty");
  return s;
}

int IntIn(const JsonPath& j, int min, int max) {
  const int v = j.Int();
  if (v < min || v > max) {
    j.Fail("value " + std::to_string(v) + " out of range [" + std::to_string(min) + ", " +
           std::to_string(max) + "]");
  }
  return v;
}

double NumberIn(const JsonPath& parent, std::string_view key, double fallback, double min,
                double max) {
  return parent.Has(key) ? parent[key].Number(min, max) : fallback;
}

int IntIn(const JsonPath& parent, std::string_view key, int fallback, int min, int max) {
  return parent.Has(key) ? IntIn(parent[key], min, max) : fallback;
}

// The table top's xy rectangle, where every spawn must lie.
struct TableRect {
  Eigen::Vector2d lo, hi;
};
TableRect TableTop() {
  const sim::TableSpec t;
  const Eigen::Vector2d c = t.center.head<2>(), h = 0.5 * t.size.head<2>();
  return {c - h, c + h};
}

Spawn ParseSpawn(const JsonPath& j) {
  j.RequireKeys({"regions", "default"});
  Spawn s;
  const TableRect table = TableTop();
  if (j.Has("regions")) {
    const JsonPath regions = j["regions"];
    if (!regions.value().is_array()) regions.Fail("expected an array of regions");
    if (regions.size() == 0) {
      regions.Fail("no regions (give at least one, or leave the key out and give `default`)");
    }
    for (size_t i = 0; i < regions.size(); ++i) {
      const JsonPath r = regions[i];
      r.RequireKeys({"name", "center", "extent", "yaw_deg"});
      SpawnRegion region;
      region.name = r.Has("name") ? Name(r["name"]) : "region_" + std::to_string(i);
      region.center = Vec<2>(r["center"], -10, 10);
      if (r.Has("extent")) region.extent = Vec<2>(r["extent"], 0.0, 2.0);
      if (r.Has("yaw_deg")) {
        region.yaw_deg = Vec<2>(r["yaw_deg"], -360, 360);
        if (region.yaw_deg[0] > region.yaw_deg[1]) {
          r["yaw_deg"].Fail("min " + Num(region.yaw_deg[0]) + " exceeds max " +
                            Num(region.yaw_deg[1]));
        }
      }
      const Eigen::Vector2d lo = region.center - 0.5 * region.extent;
      const Eigen::Vector2d hi = region.center + 0.5 * region.extent;
      if ((lo.array() < table.lo.array()).any() || (hi.array() > table.hi.array()).any()) {
        r["center"].Fail("region leaves the table top: it spans x " + Num(lo.x()) + ".." +
                         Num(hi.x()) + ", y " + Num(lo.y()) + ".." + Num(hi.y()) +
                         "; the table top spans x " + Num(table.lo.x()) + ".." + Num(table.hi.x()) +
                         ", y " + Num(table.lo.y()) + ".." + Num(table.hi.y()));
      }
      for (const auto& other : s.regions) {
        if (other.name == region.name)
          r["name"].Fail("duplicate region name '" + region.name + "'");
      }
      s.regions.push_back(region);
    }
  }
  if (j.Has("default")) {
    const JsonPath d = j["default"];
    d.RequireKeys({"xy", "yaw_deg"});
    const JsonPath xy = d["xy"];
    s.default_xy = Vec<2>(xy, -10, 10);
    if ((s.default_xy->array() < table.lo.array()).any() ||
        (s.default_xy->array() > table.hi.array()).any()) {
      xy.Fail("(" + Num(s.default_xy->x()) + ", " + Num(s.default_xy->y()) +
              ") lies off the table top");
    }
    s.default_yaw_deg = NumberIn(d, "yaw_deg", 0.0, -360, 360);
  }
  if (s.regions.empty() && !s.default_xy) j.Fail("give `regions`, `default` or both");
  return s;
}

Json SpawnToJson(const Spawn& s) {
  Json j = Json::object();
  if (!s.regions.empty()) {
    Json regions = Json::array();
    for (const auto& r : s.regions) {
      regions.push_back({{"name", r.name},
                         {"center", ToJson(r.center)},
                         {"extent", ToJson(r.extent)},
                         {"yaw_deg", ToJson(r.yaw_deg)}});
    }
    j["regions"] = regions;
  }
  if (s.default_xy) j["default"] = {{"xy", ToJson(*s.default_xy)}, {"yaw_deg", s.default_yaw_deg}};
  return j;
}

TaskObject ParseObject(const JsonPath& j) {
  j.RequireKeys({"name", "shape", "size", "mass", "friction", "rolling_friction",
                 "spinning_friction", "restitution", "rgba", "fixed", "on_side", "spawn"});
  TaskObject o;
  sim::ObjectSpec& s = o.spec;
  s.name = Name(j["name"]);
  const JsonPath shape = j["shape"];
  s.shape = sim::ParseObjectShape(shape.String(), shape.source() + ": " + shape.path());
  s.size = Vec<3>(j["size"], 0.0, kMaxObjectSize);
  // Components a shape uses must be positive; unused ones are ignored.
  const std::vector<int> used = [&]() -> std::vector<int> {
    switch (s.shape) {
      case sim::ObjectShape::kBox:
        return {0, 1, 2};
      case sim::ObjectShape::kCylinder:
        return {0, 2};
      case sim::ObjectShape::kSphere:
        return {0};
      case sim::ObjectShape::kBowl:
      case sim::ObjectShape::kPot:
      case sim::ObjectShape::kBasket:
        return {0, 1, 2};
      case sim::ObjectShape::kPlate:
      case sim::ObjectShape::kLid:
      case sim::ObjectShape::kMoka:
        return {0, 2};
    }
    return {};
  }();
  for (int k : used) {
    if (!(s.size[k] > 0))
      j["size"][static_cast<size_t>(k)].Fail("must be positive for a " + shape.String());
  }
  if ((s.shape == sim::ObjectShape::kBowl || s.shape == sim::ObjectShape::kPot) &&
      !(s.size.z() > s.size.y() && 2 * s.size.y() < s.size.x())) {
    j["size"].Fail("a " + shape.String() +
                   " needs (outer radius, wall, height) with height > wall and radius > 2 wall");
  }
  if (s.shape == sim::ObjectShape::kBasket &&
      !(s.size.x() > 4 * sim::kBasketWall && s.size.y() > 4 * sim::kBasketWall &&
        s.size.z() > 2 * sim::kBasketWall)) {
    j["size"].Fail("a basket needs sides over " + Num(4 * sim::kBasketWall) +
                   " m and a height over " + Num(2 * sim::kBasketWall) + " m");
  }
  s.fixed = j.BoolOr("fixed", false);
  s.on_side = j.BoolOr("on_side", false);
  if (s.on_side && s.shape != sim::ObjectShape::kCylinder && s.shape != sim::ObjectShape::kPot &&
      s.shape != sim::ObjectShape::kLid && s.shape != sim::ObjectShape::kMoka) {
    j["on_side"].Fail("only a cylinder, pot, lid or moka pot can lie on its side");
  }
  s.mass = NumberIn(j, "mass", s.mass, 0.0, kMaxMass);
  if (!s.fixed && !(s.mass > 0)) j["mass"].Fail("must be positive for a movable object");
  s.friction = NumberIn(j, "friction", s.friction, 0.0, kMaxFriction);
  s.rolling_friction =
      NumberIn(j, "rolling_friction", s.rolling_friction, 0.0, kMaxRollingFriction);
  s.spinning_friction =
      NumberIn(j, "spinning_friction", s.spinning_friction, 0.0, kMaxRollingFriction);
  s.restitution = NumberIn(j, "restitution", s.restitution, 0.0, 1.0);
  if (j.Has("rgba")) s.rgba = Vec<4>(j["rgba"], 0.0, 1.0).cast<float>();
  o.spawn = ParseSpawn(j["spawn"]);
  return o;
}

Json ObjectToJson(const TaskObject& o) {
  const sim::ObjectSpec& s = o.spec;
  return {{"name", s.name},
          {"shape", sim::ObjectShapeName(s.shape)},
          {"size", ToJson(s.size)},
          {"mass", s.mass},
          {"friction", s.friction},
          {"rolling_friction", s.rolling_friction},
          {"spinning_friction", s.spinning_friction},
          {"restitution", s.restitution},
          {"rgba", ToJson(s.rgba.cast<double>())},
          {"fixed", s.fixed},
          {"on_side", s.on_side},
          {"spawn", SpawnToJson(o.spawn)}};
}

TaskArticulated ParseArticulated(const JsonPath& j) {
  j.RequireKeys({"name", "urdf", "z", "friction", "joint_friction", "footprint_radius", "spawn"});
  TaskArticulated a;
  a.spec.name = Name(j["name"]);
  const JsonPath urdf = j["urdf"];
  a.spec.urdf = urdf.String();
  try {
    core::ResolveResource(a.spec.urdf);
  } catch (const InputError& e) {
    urdf.Fail(e.what());
  }
  a.spec.z = NumberIn(j, "z", a.spec.z, -kMaxHeight, kMaxHeight);
  a.spec.friction = NumberIn(j, "friction", a.spec.friction, 0.0, kMaxFriction);
  a.spec.joint_friction = NumberIn(j, "joint_friction", a.spec.joint_friction, 0.0, 1000.0);
  a.footprint_radius = NumberIn(j, "footprint_radius", 0.0, 0.0, kMaxObjectSize);
  a.spawn = ParseSpawn(j["spawn"]);
  return a;
}

Json ArticulatedToJson(const TaskArticulated& a) {
  return {{"name", a.spec.name},
          {"urdf", a.spec.urdf.string()},
          {"z", a.spec.z},
          {"friction", a.spec.friction},
          {"joint_friction", a.spec.joint_friction},
          {"footprint_radius", a.footprint_radius},
          {"spawn", SpawnToJson(a.spawn)}};
}

CameraIntrinsicsSpec ParseIntrinsics(const JsonPath& j, CameraIntrinsicsSpec c) {
  if (j.Has("fov_deg") && j.Has("fx")) j["fx"].Fail("give either fov_deg or fx, fy, cx, cy");
  c.width = IntIn(j, "width", c.width, 1, kMaxImageSide);
  c.height = IntIn(j, "height", c.height, 1, kMaxImageSide);
  if (j.Has("fx")) {
    c.fov_deg.reset();
    c.fx = j["fx"].Number(1e-3, 1e6);
    c.fy = j["fy"].Number(1e-3, 1e6);
    c.cx = j["cx"].Number(-kMaxImageSide, 2 * kMaxImageSide);
    c.cy = j["cy"].Number(-kMaxImageSide, 2 * kMaxImageSide);
  } else {
    for (const char* key : {"fy", "cx", "cy"}) {
      if (j.Has(key)) j[key].Fail("explicit intrinsics need all of fx, fy, cx, cy");
    }
    c.fov_deg = NumberIn(j, "fov_deg", c.fov_deg.value_or(60.0), 1.0, 179.0);
  }
  return c;
}

void IntrinsicsToJson(const CameraIntrinsicsSpec& c, Json& j) {
  j["width"] = c.width;
  j["height"] = c.height;
  if (c.fov_deg) {
    j["fov_deg"] = *c.fov_deg;
  } else {
    j["fx"] = c.fx;
    j["fy"] = c.fy;
    j["cx"] = c.cx;
    j["cy"] = c.cy;
  }
}

CameraSpecs ParseCameras(const JsonPath& j) {
  j.RequireKeys({"front", "wrist"});
  CameraSpecs c;
  if (j.Has("front")) {
    const JsonPath f = j["front"];
    f.RequireKeys({"target", "distance", "azimuth_deg", "elevation_deg", "fov_deg", "fx", "fy",
                   "cx", "cy", "width", "height"});
    if (f.Has("target")) c.front.target = Vec<3>(f["target"], -10, 10);
    c.front.distance = NumberIn(f, "distance", c.front.distance, 1e-2, kMaxCameraDistance);
    c.front.azimuth_deg = NumberIn(f, "azimuth_deg", c.front.azimuth_deg, -360, 360);
    c.front.elevation_deg = NumberIn(f, "elevation_deg", c.front.elevation_deg, -89, 89);
    c.front.intrinsics = ParseIntrinsics(f, c.front.intrinsics);
  }
  if (j.Has("wrist")) {
    const JsonPath w = j["wrist"];
    w.RequireKeys({"link", "fov_deg", "fx", "fy", "cx", "cy", "width", "height"});
    if (w.Has("link")) c.wrist.link = Name(w["link"]);
    c.wrist.intrinsics = ParseIntrinsics(w, c.wrist.intrinsics);
  }
  return c;
}

Json CamerasToJson(const CameraSpecs& c) {
  Json front = {{"target", ToJson(c.front.target)},
                {"distance", c.front.distance},
                {"azimuth_deg", c.front.azimuth_deg},
                {"elevation_deg", c.front.elevation_deg}};
  IntrinsicsToJson(c.front.intrinsics, front);
  Json wrist = {{"link", c.wrist.link}};
  IntrinsicsToJson(c.wrist.intrinsics, wrist);
  return {{"front", front}, {"wrist", wrist}};
}

const char* SuccessTypeName(SuccessSpec::Type t) {
  switch (t) {
    case SuccessSpec::Type::kContact:
      return "contact";
    case SuccessSpec::Type::kLift:
      return "lift";
    case SuccessSpec::Type::kPlace:
      return "place";
    case SuccessSpec::Type::kJoint:
      return "joint";
    case SuccessSpec::Type::kUpright:
      return "upright";
    case SuccessSpec::Type::kInside:
      return "inside";
    case SuccessSpec::Type::kCover:
      return "cover";
    case SuccessSpec::Type::kAll:
      return "all";
  }
  return "?";
}

// `nested`: a member of an `all`, which takes no hold_steps of its own.
SuccessSpec ParseSuccess(const JsonPath& j, const TaskSpec& task, bool nested) {
  SuccessSpec s;
  if (!j.value().is_object()) j.Fail("expected an object with a `type`");
  const JsonPath type = j["type"];
  const std::string t = type.String();
  auto object_ref = [&](std::string_view key) {
    const JsonPath r = j[key];
    const std::string name = r.String();
    if (task.ObjectIndex(name) < 0) r.Fail("no object named '" + name + "' in `objects`");
    return name;
  };
  auto target_ref = [&]() {
    const std::string name = object_ref("target");
    if (name == s.object) j["target"].Fail("the target must differ from the object");
    return name;
  };
  // The keys of every type, then those of this one.
  auto keys = [&](std::vector<std::string_view> own) {
    own.insert(own.begin(), {"type", "contact_distance"});
    if (!nested) own.push_back("hold_steps");
    if (nested && j.Has("hold_steps")) {
      j["hold_steps"].Fail("a member of `all` takes no hold_steps; set it on the `all`");
    }
    j.RequireKeys(own);
  };
  s.contact_distance = NumberIn(j, "contact_distance", s.contact_distance, 0.0, 0.05);
  if (!nested) s.hold_steps = IntIn(j, "hold_steps", s.hold_steps, 1, kMaxSteps);
  auto at_rest = [&]() { s.max_speed = NumberIn(j, "max_speed", s.max_speed, 1e-6, 10.0); };
  auto tilt = [&](double fallback) {
    s.max_tilt_deg = NumberIn(j, "max_tilt_deg", fallback, 0.0, 90.0);
  };
  if (t == "contact") {
    keys({"object"});
    s.type = SuccessSpec::Type::kContact;
    s.object = object_ref("object");
  } else if (t == "lift") {
    keys({"object", "height", "require_contact"});
    s.type = SuccessSpec::Type::kLift;
    s.object = object_ref("object");
    s.height = j["height"].Number(1e-3, kMaxHeight);
    s.require_contact = j.BoolOr("require_contact", s.require_contact);
  } else if (t == "place") {
    keys({"object", "target", "target_link", "target_radius", "footprint_margin", "max_speed"});
    s.type = SuccessSpec::Type::kPlace;
    s.object = object_ref("object");
    const std::string target = j["target"].String();
    if (const int a = task.ArticulatedIndex(target); a >= 0) {
      // A disc about a link of an articulated object (a stove's burner).
      s.target = target;
      const JsonPath link = j["target_link"];
      s.target_link = Name(link);
      const auto urdf = core::ResolveResource(task.articulated[a].spec.urdf);
      bool found = false;
      for (const auto& l : sim::LoadUrdf(urdf).links) found = found || l.name == s.target_link;
      if (!found) link.Fail("no link '" + s.target_link + "' in " + urdf.string());
      s.target_radius = j["target_radius"].Number(1e-3, kMaxObjectSize);
    } else {
      if (task.ObjectIndex(target) < 0) {
        j["target"].Fail("no object named '" + target + "' in `objects` or `articulated`");
      }
      for (const char* key : {"target_link", "target_radius"}) {
        if (j.Has(key)) j[key].Fail("only for a target that names an articulated object");
      }
      s.target = target_ref();
    }
    s.footprint_margin = NumberIn(j, "footprint_margin", s.footprint_margin, -0.1, 0.1);
    at_rest();
  } else if (t == "joint") {
    keys({"articulated", "joint", "min_position", "released"});
    s.type = SuccessSpec::Type::kJoint;
    const JsonPath a = j["articulated"];
    s.articulated = a.String();
    const int i = task.ArticulatedIndex(s.articulated);
    if (i < 0) a.Fail("no articulated object named '" + s.articulated + "' in `articulated`");
    const JsonPath joint = j["joint"];
    s.joint = joint.String();
    const auto urdf = core::ResolveResource(task.articulated[i].spec.urdf);
    const sim::RobotModel model = sim::LoadUrdf(urdf);
    bool movable = false;
    for (const auto& jt : model.joints) movable = movable || (jt.name == s.joint && jt.movable());
    if (!movable) joint.Fail("no movable joint '" + s.joint + "' in " + urdf.string());
    s.min_position = j["min_position"].Number(-100, 100);
    s.released = j.BoolOr("released", s.released);
  } else if (t == "upright") {
    keys({"object", "max_tilt_deg", "max_speed"});
    s.type = SuccessSpec::Type::kUpright;
    s.object = object_ref("object");
    tilt(15.0);
    at_rest();
  } else if (t == "inside") {
    keys({"object", "target", "footprint_margin", "max_speed"});
    s.type = SuccessSpec::Type::kInside;
    s.object = object_ref("object");
    s.target = target_ref();
    const TaskObject& c = task.objects[task.ObjectIndex(s.target)];
    ContainerInterior interior;
    if (!Interior(c.spec, &interior)) {
      j["target"].Fail("'" + s.target + "' is a " + sim::ObjectShapeName(c.spec.shape) +
                       ", not a container (basket, pot, bowl)");
    }
    s.footprint_margin = NumberIn(j, "footprint_margin", s.footprint_margin, -0.1, 0.1);
    at_rest();
  } else if (t == "cover") {
    keys({"object", "target", "min_fraction", "max_tilt_deg", "max_gap", "max_speed"});
    s.type = SuccessSpec::Type::kCover;
    s.object = object_ref("object");
    s.target = target_ref();
    s.min_fraction = NumberIn(j, "min_fraction", s.min_fraction, 1e-3, 1.0);
    tilt(10.0);
    s.max_gap = NumberIn(j, "max_gap", s.max_gap, 0.0, 0.1);
    at_rest();
  } else if (t == "all") {
    keys({"all"});
    s.type = SuccessSpec::Type::kAll;
    const JsonPath members = j["all"];
    if (!members.value().is_array() || members.size() == 0) {
      members.Fail("expected a non-empty array of predicates");
    }
    for (size_t k = 0; k < members.size(); ++k) {
      s.all.push_back(ParseSuccess(members[k], task, /*nested=*/true));
    }
  } else {
    type.Fail("unknown success type \"" + t +
              "\" (contact, lift, place, joint, upright, inside, cover, all)");
  }
  return s;
}

Json SuccessToJson(const SuccessSpec& s, bool nested) {
  Json j = {{"type", SuccessTypeName(s.type)}, {"contact_distance", s.contact_distance}};
  if (!nested) j["hold_steps"] = s.hold_steps;
  switch (s.type) {
    case SuccessSpec::Type::kContact:
      j["object"] = s.object;
      break;
    case SuccessSpec::Type::kLift:
      j["object"] = s.object;
      j["height"] = s.height;
      j["require_contact"] = s.require_contact;
      break;
    case SuccessSpec::Type::kPlace:
    case SuccessSpec::Type::kInside:
      j["object"] = s.object;
      j["target"] = s.target;
      if (!s.target_link.empty()) {
        j["target_link"] = s.target_link;
        j["target_radius"] = s.target_radius;
      }
      j["footprint_margin"] = s.footprint_margin;
      j["max_speed"] = s.max_speed;
      break;
    case SuccessSpec::Type::kJoint:
      j["articulated"] = s.articulated;
      j["joint"] = s.joint;
      j["min_position"] = s.min_position;
      j["released"] = s.released;
      break;
    case SuccessSpec::Type::kUpright:
      j["object"] = s.object;
      j["max_tilt_deg"] = s.max_tilt_deg;
      j["max_speed"] = s.max_speed;
      break;
    case SuccessSpec::Type::kCover:
      j["object"] = s.object;
      j["target"] = s.target;
      j["min_fraction"] = s.min_fraction;
      j["max_tilt_deg"] = s.max_tilt_deg;
      j["max_gap"] = s.max_gap;
      j["max_speed"] = s.max_speed;
      break;
    case SuccessSpec::Type::kAll: {
      Json members = Json::array();
      for (const SuccessSpec& c : s.all) members.push_back(SuccessToJson(c, true));
      j["all"] = members;
      break;
    }
  }
  return j;
}

ExpertSpec ParseExpert(const JsonPath& j) {
  j.RequireKeys({"approach_height", "grasp_height_offset", "lift_height", "carry_height",
                 "place_clearance", "retreat_height", "pull_distance", "turn_deg", "turn_step_deg",
                 "handle_link", "align_yaw",
                 "max_step", "fine_step", "reach_tolerance", "pregrasp_opening", "close_steps",
                 "release_steps", "settle_steps", "max_phase_steps", "noise_std",
                 "rotation_noise_std"});
  ExpertSpec e;
  e.approach_height = NumberIn(j, "approach_height", e.approach_height, 0.0, kMaxHeight);
  if (j.Has("grasp_height_offset") && j["grasp_height_offset"].value().is_array()) {
    const JsonPath a = j["grasp_height_offset"];
    if (a.size() == 0) a.Fail("expected a number or a non-empty array of numbers");
    for (size_t k = 0; k < a.size(); ++k) {
      e.stage_grasp_height_offsets.push_back(a[k].Number(-kMaxObjectSize, kMaxObjectSize));
    }
  } else {
    e.grasp_height_offset =
        NumberIn(j, "grasp_height_offset", e.grasp_height_offset, -kMaxObjectSize, kMaxObjectSize);
  }
  e.lift_height = NumberIn(j, "lift_height", e.lift_height, 0.0, kMaxHeight);
  e.carry_height = NumberIn(j, "carry_height", e.carry_height, 0.0, kMaxHeight);
  e.place_clearance = NumberIn(j, "place_clearance", e.place_clearance, 0.0, kMaxHeight);
  e.retreat_height = NumberIn(j, "retreat_height", e.retreat_height, 0.0, kMaxHeight);
  e.pull_distance = NumberIn(j, "pull_distance", e.pull_distance, 0.0, kMaxHeight);
  e.turn_deg = NumberIn(j, "turn_deg", e.turn_deg, -360.0, 360.0);
  e.turn_step_deg = NumberIn(j, "turn_step_deg", e.turn_step_deg, 0.1, 25.0);
  if (j.Has("handle_link")) e.handle_link = Name(j["handle_link"]);
  e.align_yaw = j.BoolOr("align_yaw", e.align_yaw);
  e.max_step = NumberIn(j, "max_step", e.max_step, 1e-4, kMaxStep);
  e.fine_step = NumberIn(j, "fine_step", e.fine_step, 1e-4, kMaxStep);
  e.reach_tolerance = NumberIn(j, "reach_tolerance", e.reach_tolerance, 1e-5, 0.1);
  e.pregrasp_opening = NumberIn(j, "pregrasp_opening", e.pregrasp_opening, 0.0, 1.0);
  e.close_steps = IntIn(j, "close_steps", e.close_steps, 1, 1000);
  e.release_steps = IntIn(j, "release_steps", e.release_steps, 1, 1000);
  e.settle_steps = IntIn(j, "settle_steps", e.settle_steps, 0, 1000);
  e.max_phase_steps = IntIn(j, "max_phase_steps", e.max_phase_steps, 1, kMaxSteps);
  e.noise_std = NumberIn(j, "noise_std", e.noise_std, 0.0, 0.05);
  e.rotation_noise_std = NumberIn(j, "rotation_noise_std", e.rotation_noise_std, 0.0, 0.5);
  return e;
}

Json ExpertToJson(const ExpertSpec& e) {
  return {{"approach_height", e.approach_height},
          {"grasp_height_offset", e.stage_grasp_height_offsets.empty()
                                      ? Json(e.grasp_height_offset)
                                      : Json(e.stage_grasp_height_offsets)},
          {"lift_height", e.lift_height},
          {"carry_height", e.carry_height},
          {"place_clearance", e.place_clearance},
          {"retreat_height", e.retreat_height},
          {"pull_distance", e.pull_distance},
          {"turn_deg", e.turn_deg},
          {"turn_step_deg", e.turn_step_deg},
          {"handle_link", e.handle_link},
          {"align_yaw", e.align_yaw},
          {"max_step", e.max_step},
          {"fine_step", e.fine_step},
          {"reach_tolerance", e.reach_tolerance},
          {"pregrasp_opening", e.pregrasp_opening},
          {"close_steps", e.close_steps},
          {"release_steps", e.release_steps},
          {"settle_steps", e.settle_steps},
          {"max_phase_steps", e.max_phase_steps},
          {"noise_std", e.noise_std},
          {"rotation_noise_std", e.rotation_noise_std}};
}

}  // namespace

int TaskSpec::ObjectIndex(const std::string& object_name) const {
  for (size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].spec.name == object_name) return static_cast<int>(i);
  }
  return -1;
}

int TaskSpec::ArticulatedIndex(const std::string& articulated_name) const {
  for (size_t i = 0; i < articulated.size(); ++i) {
    if (articulated[i].spec.name == articulated_name) return static_cast<int>(i);
  }
  return -1;
}

TaskSpec ParseTask(const Json& json, const std::string& source) {
  const JsonPath root(json, source);
  root.RequireKeys({"name", "instruction", "objects", "articulated", "spawn_clearance", "cameras",
                    "control", "success", "expert", "cues"});
  TaskSpec t;
  t.name = Name(root["name"]);
  t.instruction = root["instruction"].String();
  std::vector<std::string> names;
  auto add_name = [&](const JsonPath& where, const std::string& name) {
    for (const auto& n : names) {
      if (n == name) where.Fail("duplicate name '" + name + "'");
    }
    names.push_back(name);
  };
  if (root.Has("objects")) {
    const JsonPath objects = root["objects"];
    if (!objects.value().is_array()) objects.Fail("expected an array of objects");
    for (size_t i = 0; i < objects.size(); ++i) {
      t.objects.push_back(ParseObject(objects[i]));
      add_name(objects[i]["name"], t.objects.back().spec.name);
    }
  }
  if (root.Has("articulated")) {
    const JsonPath articulated = root["articulated"];
    if (!articulated.value().is_array()) articulated.Fail("expected an array");
    for (size_t i = 0; i < articulated.size(); ++i) {
      t.articulated.push_back(ParseArticulated(articulated[i]));
      add_name(articulated[i]["name"], t.articulated.back().spec.name);
    }
  }
  t.spawn_clearance = NumberIn(root, "spawn_clearance", t.spawn_clearance, 0.0, 1.0);
  if (root.Has("cameras")) t.cameras = ParseCameras(root["cameras"]);
  if (root.Has("control")) {
    const JsonPath c = root["control"];
    c.RequireKeys({"control_hz", "physics_hz", "solver_iterations", "gravity", "max_steps"});
    t.physics.control_hz = NumberIn(c, "control_hz", t.physics.control_hz, 0.1, 1000.0);
    t.physics.physics_hz = NumberIn(c, "physics_hz", t.physics.physics_hz, 1.0, 100000.0);
    const double ratio = t.physics.physics_hz / t.physics.control_hz;
    if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1) {
      c["physics_hz"].Fail("physics_hz / control_hz must be a positive integer");
    }
    t.physics.solver_iterations =
        IntIn(c, "solver_iterations", t.physics.solver_iterations, 1, 10000);
    t.physics.gravity = NumberIn(c, "gravity", t.physics.gravity, 0.0, 100.0);
    t.max_steps = IntIn(c, "max_steps", t.max_steps, 1, kMaxSteps);
  }
  t.success = ParseSuccess(root["success"], t, /*nested=*/false);
  if (root.Has("expert")) t.expert = ParseExpert(root["expert"]);
  if (root.Has("cues")) t.cues = cue::ParseCueList(root["cues"]);
  if (!t.expert.stage_grasp_height_offsets.empty()) {
    const size_t stages = t.success.type == SuccessSpec::Type::kAll ? t.success.all.size() : 1;
    if (t.expert.stage_grasp_height_offsets.size() != stages) {
      throw InputError(source + ": expert.grasp_height_offset: " +
                       std::to_string(t.expert.stage_grasp_height_offsets.size()) +
                       " offsets for " + std::to_string(stages) + " stages of the expert");
    }
  }
  std::vector<const SuccessSpec*> joints;
  if (t.success.type == SuccessSpec::Type::kJoint) joints.push_back(&t.success);
  for (const SuccessSpec& m : t.success.all) {
    if (m.type == SuccessSpec::Type::kJoint) joints.push_back(&m);
  }
  for (const SuccessSpec* joint : joints) {
    const int i = t.ArticulatedIndex(joint->articulated);
    const auto urdf = core::ResolveResource(t.articulated[i].spec.urdf);
    const sim::RobotModel model = sim::LoadUrdf(urdf);
    bool found = false;
    for (const auto& link : model.links) found = found || link.name == t.expert.handle_link;
    if (!found) {
      const std::string where = root.Has("expert") && root["expert"].Has("handle_link")
                                    ? "expert.handle_link"
                                    : "expert.handle_link (default)";
      throw InputError(source + ": " + where + ": no link '" + t.expert.handle_link + "' in " +
                       urdf.string());
    }
  }
  t.source = source;
  return t;
}

TaskSpec LoadTask(const std::filesystem::path& path) {
  const auto resolved = core::ResolveResource(path);
  TaskSpec t = ParseTask(core::ReadJsonFile(resolved), resolved.string());
  t.source = resolved;
  return t;
}

Json TaskToJson(const TaskSpec& t) {
  Json objects = Json::array(), articulated = Json::array();
  for (const auto& o : t.objects) objects.push_back(ObjectToJson(o));
  for (const auto& a : t.articulated) articulated.push_back(ArticulatedToJson(a));
  return {{"name", t.name},
          {"instruction", t.instruction},
          {"objects", objects},
          {"articulated", articulated},
          {"spawn_clearance", t.spawn_clearance},
          {"cameras", CamerasToJson(t.cameras)},
          {"control",
           {{"control_hz", t.physics.control_hz},
            {"physics_hz", t.physics.physics_hz},
            {"solver_iterations", t.physics.solver_iterations},
            {"gravity", t.physics.gravity},
            {"max_steps", t.max_steps}}},
          {"success", SuccessToJson(t.success, /*nested=*/false)},
          {"expert", ExpertToJson(t.expert)},
          {"cues", cue::CueListToJson(t.cues)}};
}

}  // namespace axisbench::task
