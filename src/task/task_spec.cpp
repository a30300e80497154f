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

using core::FieldList;
using core::FieldScope;
using core::Json;
using core::JsonPath;
using core::Range;

// Plausibility bounds of the loader (values outside are typos, not experiments).
constexpr double kMaxObjectSize = 1.0;       // m, any size component
constexpr double kMaxMass = 50.0;            // kg
constexpr double kMaxFriction = 10.0;        // Coulomb coefficient
constexpr double kMaxRollingFriction = 0.1;  // m
constexpr double kMaxHeight = 2.0;           // m, heights and distances above the table
constexpr double kMaxStep = 0.2;             // m per control step
constexpr double kMaxCameraDistance = 10.0;  // m
constexpr int kMaxImageSide = 4096;          // pixels
constexpr double kMaxCoordinate = 10.0;      // m, any world coordinate
constexpr double kMaxYawDeg = 360.0;

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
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

bool OnTable(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const TableRect table = TableTop();
  return !((lo.array() < table.lo.array()).any() || (hi.array() > table.hi.array()).any());
}

const FieldList<SpawnRegion>& RegionFields() {
  static const FieldList<SpawnRegion> list =
      FieldList<SpawnRegion>()
          .String("name", &SpawnRegion::name, core::kNonEmpty,
                  "unique within the list (read: region_<i> if left out)")
          .Vector("center", &SpawnRegion::center, Range::Closed(-kMaxCoordinate, kMaxCoordinate),
                  "m, world xy")
          .Required()
          .Vector("extent", &SpawnRegion::extent, Range::Closed(0.0, 2.0),
                  "m, full width along world x and y")
          .Vector("yaw_deg", &SpawnRegion::yaw_deg, Range::Closed(-kMaxYawDeg, kMaxYawDeg),
                  "[min, max] yaw about +z, degrees")
          .Check([](const SpawnRegion& r, const FieldScope& scope) {
            if (r.yaw_deg[0] > r.yaw_deg[1]) {
              scope.Fail("yaw_deg",
                         "min " + Num(r.yaw_deg[0]) + " exceeds max " + Num(r.yaw_deg[1]));
            }
            const Eigen::Vector2d lo = r.center - 0.5 * r.extent;
            const Eigen::Vector2d hi = r.center + 0.5 * r.extent;
            if (!OnTable(lo, hi)) {
              const TableRect table = TableTop();
              scope.Fail("center", "region leaves the table top: it spans x " + Num(lo.x()) + ".." +
                                       Num(hi.x()) + ", y " + Num(lo.y()) + ".." + Num(hi.y()) +
                                       "; the table top spans x " + Num(table.lo.x()) + ".." +
                                       Num(table.hi.x()) + ", y " + Num(table.lo.y()) + ".." +
                                       Num(table.hi.y()));
            }
          });
  return list;
}

// Spawn::default_xy and default_yaw_deg, the JSON object `default`.
struct DefaultPose {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // m, world xy
  double yaw_deg = 0.0;
};

const FieldList<DefaultPose>& DefaultPoseFields() {
  static const FieldList<DefaultPose> list =
      FieldList<DefaultPose>()
          .Vector("xy", &DefaultPose::xy, Range::Closed(-kMaxCoordinate, kMaxCoordinate),
                  "m, world xy, on the table top")
          .Required()
          .Number("yaw_deg", &DefaultPose::yaw_deg, Range::Closed(-kMaxYawDeg, kMaxYawDeg),
                  "degrees about +z")
          .Check([](const DefaultPose& d, const FieldScope& scope) {
            if (!OnTable(d.xy, d.xy)) {
              scope.Fail("xy",
                         "(" + Num(d.xy.x()) + ", " + Num(d.xy.y()) + ") lies off the table top");
            }
          });
  return list;
}

const FieldList<Spawn>& SpawnFields() {
  static const FieldList<Spawn> list =
      FieldList<Spawn>()
          .Array("regions", &Spawn::regions, RegionFields(), "at least one when given")
          .When([](const Spawn& s) { return !s.regions.empty(); })
          .Custom(
              "default",
              [](const JsonPath& j, Spawn& s) {
                const DefaultPose d = DefaultPoseFields().Read(j);
                s.default_xy = d.xy;
                s.default_yaw_deg = d.yaw_deg;
              },
              [](const Spawn& s) {
                return DefaultPoseFields().Write({*s.default_xy, s.default_yaw_deg});
              },
              [](const Spawn& s, const FieldScope& scope) {
                if (s.default_xy) {
                  DefaultPoseFields().Validate({*s.default_xy, s.default_yaw_deg},
                                               scope.Child("default"));
                }
              },
              "xy and yaw_deg of the fixed placement")
          .When([](const Spawn& s) { return s.default_xy.has_value(); })
          .AfterRead([](const JsonPath&, Spawn& s) {
            for (size_t i = 0; i < s.regions.size(); ++i) {
              if (s.regions[i].name.empty()) s.regions[i].name = "region_" + std::to_string(i);
            }
          })
          .Check([](const Spawn& s, const FieldScope& scope) {
            if (scope.Given("regions") && s.regions.empty()) {
              scope.Fail("regions",
                         "no regions (give at least one, or leave the key out and give "
                         "`default`)");
            }
            for (size_t i = 0; i < s.regions.size(); ++i) {
              for (size_t k = 0; k < i; ++k) {
                if (s.regions[k].name == s.regions[i].name) {
                  scope.Fail("regions[" + std::to_string(i) + "].name",
                             "duplicate region name '" + s.regions[i].name + "'");
                }
              }
            }
            if (s.regions.empty() && !s.default_xy) scope.Fail("give `regions`, `default` or both");
          });
  return list;
}

const FieldList<sim::ObjectSpec>& ObjectSpecFields() {
  using sim::ObjectShape;
  using sim::ObjectSpec;
  static const FieldList<ObjectSpec> list =
      FieldList<ObjectSpec>()
          .String("name", &ObjectSpec::name, core::kNonEmpty,
                  "unique among objects and articulated objects")
          .Required()
          .Custom<ObjectShape>(
              "shape", &ObjectSpec::shape,
              [](const JsonPath& j, ObjectShape& shape) {
                shape = sim::ParseObjectShape(j.String(), j.source() + ": " + j.path());
              },
              [](const ObjectShape& shape) { return Json(sim::ObjectShapeName(shape)); })
          .Required()
          .Vector("size", &ObjectSpec::size, Range::Closed(0.0, kMaxObjectSize),
                  "m, by shape (sim::ObjectSpec::size)")
          .Required()
          .Number("mass", &ObjectSpec::mass, Range::Closed(0.0, kMaxMass), "kg")
          .Number("friction", &ObjectSpec::friction, Range::Closed(0.0, kMaxFriction),
                  "Coulomb coefficient")
          .Number("rolling_friction", &ObjectSpec::rolling_friction,
                  Range::Closed(0.0, kMaxRollingFriction), "m")
          .Number("spinning_friction", &ObjectSpec::spinning_friction,
                  Range::Closed(0.0, kMaxRollingFriction), "m")
          .Number("restitution", &ObjectSpec::restitution, Range::Closed(0.0, 1.0))
          .Vector("rgba", &ObjectSpec::rgba, Range::Closed(0.0, 1.0), "colour")
          .Bool("fixed", &ObjectSpec::fixed, "static (infinite mass)")
          .Bool("on_side", &ObjectSpec::on_side, "rests on its side (round shapes)")
          .Check([](const ObjectSpec& s, const FieldScope& scope) {
            const std::string shape = sim::ObjectShapeName(s.shape);
            // Components a shape uses must be positive; unused ones are ignored.
            const std::vector<int> used = [&]() -> std::vector<int> {
              switch (s.shape) {
                case ObjectShape::kBox:
                case ObjectShape::kBowl:
                case ObjectShape::kPot:
                case ObjectShape::kBasket:
                  return {0, 1, 2};
                case ObjectShape::kCylinder:
                case ObjectShape::kPlate:
                case ObjectShape::kLid:
                case ObjectShape::kMoka:
                  return {0, 2};
                case ObjectShape::kSphere:
                  return {0};
              }
              return {};
            }();
            for (int k : used) {
              if (!(s.size[k] > 0)) {
                scope.Fail("size[" + std::to_string(k) + "]", "must be positive for a " + shape);
              }
            }
            if ((s.shape == ObjectShape::kBowl || s.shape == ObjectShape::kPot) &&
                !(s.size.z() > s.size.y() && 2 * s.size.y() < s.size.x())) {
              scope.Fail("size", "a " + shape +
                                     " needs (outer radius, wall, height) with height > wall and "
                                     "radius > 2 wall");
            }
            if (s.shape == ObjectShape::kBasket &&
                !(s.size.x() > 4 * sim::kBasketWall && s.size.y() > 4 * sim::kBasketWall &&
                  s.size.z() > 2 * sim::kBasketWall)) {
              scope.Fail("size", "a basket needs sides over " + Num(4 * sim::kBasketWall) +
                                     " m and a height over " + Num(2 * sim::kBasketWall) + " m");
            }
            if (s.on_side && s.shape != ObjectShape::kCylinder && s.shape != ObjectShape::kPot &&
                s.shape != ObjectShape::kLid && s.shape != ObjectShape::kMoka) {
              scope.Fail("on_side", "only a cylinder, pot, lid or moka pot can lie on its side");
            }
            if (!s.fixed && !(s.mass > 0))
              scope.Fail("mass", "must be positive for a movable object");
          });
  return list;
}

const FieldList<TaskObject>& ObjectFields() {
  static const FieldList<TaskObject> list = FieldList<TaskObject>()
                                                .Inline(&TaskObject::spec, ObjectSpecFields())
                                                .Struct("spawn", &TaskObject::spawn, SpawnFields())
                                                .Required();
  return list;
}

const FieldList<sim::ArticulatedSpec>& ArticulatedSpecFields() {
  using sim::ArticulatedSpec;
  static const FieldList<ArticulatedSpec> list =
      FieldList<ArticulatedSpec>()
          .String("name", &ArticulatedSpec::name, core::kNonEmpty, "unique")
          .Required()
          .Custom<std::filesystem::path>(
              "urdf", &ArticulatedSpec::urdf,
              [](const JsonPath& j, std::filesystem::path& urdf) { urdf = j.String(); },
              [](const std::filesystem::path& urdf) { return Json(urdf.string()); },
              [](const std::filesystem::path& urdf, const FieldScope& scope) {
                try {
                  core::ResolveResource(urdf);
                } catch (const InputError& e) {
                  scope.Fail(e.what());
                }
              },
              "path, resolved through core::ResolveResource")
          .Required()
          .Number("z", &ArticulatedSpec::z, Range::Closed(-kMaxHeight, kMaxHeight),
                  "m, base frame above the table top")
          .Number("friction", &ArticulatedSpec::friction, Range::Closed(0.0, kMaxFriction),
                  "contact friction of its links")
          .Number("joint_friction", &ArticulatedSpec::joint_friction, Range::Closed(0.0, 1000.0),
                  "N or N m, on every movable joint");
  return list;
}

const FieldList<TaskArticulated>& ArticulatedFields() {
  static const FieldList<TaskArticulated> list =
      FieldList<TaskArticulated>()
          .Inline(&TaskArticulated::spec, ArticulatedSpecFields())
          .Number("footprint_radius", &TaskArticulated::footprint_radius,
                  Range::Closed(0.0, kMaxObjectSize), "m, disc kept clear when spawning")
          .Struct("spawn", &TaskArticulated::spawn, SpawnFields())
          .Required();
  return list;
}

const FieldList<CameraIntrinsicsSpec>& IntrinsicsFields() {
  using C = CameraIntrinsicsSpec;
  auto explicit_k = [](const C& c) { return !c.fov_deg.has_value(); };
  static const FieldList<C> list =
      FieldList<C>()
          .Number("fov_deg", &C::fov_deg, Range::Closed(1.0, 179.0),
                  "degrees, vertical, over the full image height")
          .Number("fx", &C::fx, Range::Closed(1e-3, 1e6), "pixels")
          .When(explicit_k)
          .Number("fy", &C::fy, Range::Closed(1e-3, 1e6), "pixels")
          .When(explicit_k)
          .Number("cx", &C::cx, Range::Closed(-kMaxImageSide, 2 * kMaxImageSide), "pixels")
          .When(explicit_k)
          .Number("cy", &C::cy, Range::Closed(-kMaxImageSide, 2 * kMaxImageSide), "pixels")
          .When(explicit_k)
          .Int("width", &C::width, 1, kMaxImageSide, "pixels")
          .Int("height", &C::height, 1, kMaxImageSide, "pixels")
          .BeforeRead([](const JsonPath& j) {
            if (j.Has("fov_deg") && j.Has("fx")) {
              j["fx"].Fail("give either fov_deg or fx, fy, cx, cy");
            }
            for (const char* key : {"fy", "cx", "cy"}) {
              if (j.Has("fx")) {
                j[key];  // throws "required key is missing"
              } else if (j.Has(key)) {
                j[key].Fail("explicit intrinsics need all of fx, fy, cx, cy");
              }
            }
          })
          .AfterRead([](const JsonPath& j, C& c) {
            if (j.Has("fx")) c.fov_deg.reset();
          });
  return list;
}

const FieldList<FrontCameraSpec>& FrontCameraFields() {
  using F = FrontCameraSpec;
  static const FieldList<F> list =
      FieldList<F>()
          .Vector("target", &F::target, Range::Closed(-kMaxCoordinate, kMaxCoordinate),
                  "m, world point looked at")
          .Number("distance", &F::distance, Range::Closed(1e-2, kMaxCameraDistance),
                  "m from the target")
          .Number("azimuth_deg", &F::azimuth_deg, Range::Closed(-kMaxYawDeg, kMaxYawDeg),
                  "degrees, 0 on the +x side")
          .Number("elevation_deg", &F::elevation_deg, Range::Closed(-89.0, 89.0),
                  "degrees, positive up")
          .Inline(&F::intrinsics, IntrinsicsFields());
  return list;
}

const FieldList<WristCameraSpec>& WristCameraFields() {
  using W = WristCameraSpec;
  static const FieldList<W> list =
      FieldList<W>()
          .String("link", &W::link, core::kNonEmpty, "robot URDF link (optical frame)")
          .Inline(&W::intrinsics, IntrinsicsFields());
  return list;
}

const FieldList<CameraSpecs>& CameraFields() {
  static const FieldList<CameraSpecs> list =
      FieldList<CameraSpecs>()
          .Struct("front", &CameraSpecs::front, FrontCameraFields())
          .Struct("wrist", &CameraSpecs::wrist, WristCameraFields());
  return list;
}

const FieldList<sim::PhysicsConfig>& PhysicsFields() {
  using P = sim::PhysicsConfig;
  static const FieldList<P> list =
      FieldList<P>()
          .Number("control_hz", &P::control_hz, Range::Closed(0.1, 1000.0), "Hz, action rate")
          .Number("physics_hz", &P::physics_hz, Range::Closed(1.0, 100000.0),
                  "Hz, Bullet substep rate")
          .Int("solver_iterations", &P::solver_iterations, 1, 10000)
          .Number("gravity", &P::gravity, Range::Closed(0.0, 100.0), "m/s^2 along -z")
          .Check([](const P& p, const FieldScope& scope) {
            const double ratio = p.physics_hz / p.control_hz;
            if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1) {
              scope.Fail("physics_hz", "physics_hz / control_hz must be a positive integer");
            }
          });
  return list;
}

const FieldList<TaskSpec>& ControlFields() {
  static const FieldList<TaskSpec> list =
      FieldList<TaskSpec>()
          .Inline(&TaskSpec::physics, PhysicsFields())
          .Int("max_steps", &TaskSpec::max_steps, 1, kMaxTaskSteps, "control steps per episode");
  return list;
}

const FieldList<ExpertSpec>& ExpertFieldList() {
  using E = ExpertSpec;
  const Range height = Range::Closed(0.0, kMaxHeight);
  const Range step = Range::Closed(1e-4, kMaxStep);
  const Range offset = Range::Closed(-kMaxObjectSize, kMaxObjectSize);
  static const FieldList<E> list =
      FieldList<E>()
          .Number("approach_height", &E::approach_height, height,
                  "m above the grasp point before descending")
          .Custom(
              "grasp_height_offset",
              // A number for every stage, or an array of one per stage.
              [offset](const JsonPath& j, E& e) {
                if (j.value().is_array()) {
                  if (j.size() == 0) j.Fail("expected a number or a non-empty array of numbers");
                  e.stage_grasp_height_offsets.clear();
                  for (size_t k = 0; k < j.size(); ++k) {
                    e.stage_grasp_height_offsets.push_back(j[k].Number(offset.min, offset.max));
                  }
                } else {
                  e.grasp_height_offset = j.Number(offset.min, offset.max);
                }
              },
              [](const E& e) {
                return e.stage_grasp_height_offsets.empty() ? Json(e.grasp_height_offset)
                                                            : Json(e.stage_grasp_height_offsets);
              },
              [offset](const E& e, const FieldScope& scope) {
                auto check = [&](double v, const std::string& key) {
                  if (!offset.Contains(v)) {
                    scope.Fail(key, "value " + Num(v) + " out of range " + offset.ToString());
                  }
                };
                check(e.grasp_height_offset, "grasp_height_offset");
                for (size_t k = 0; k < e.stage_grasp_height_offsets.size(); ++k) {
                  check(e.stage_grasp_height_offsets[k],
                        "grasp_height_offset[" + std::to_string(k) + "]");
                }
              },
              "m, grasp TCP height relative to the object's COM; or one per stage")
          .Number("lift_height", &E::lift_height, height, "m the TCP rises after closing")
          .Number("carry_height", &E::carry_height, height,
                  "m, held object's bottom above the target's top in transit")
          .Number("place_clearance", &E::place_clearance, height,
                  "m, held object's bottom above the target's top at release")
          .Number("retreat_height", &E::retreat_height, height, "m the TCP rises after releasing")
          .Number("pull_distance", &E::pull_distance, height,
                  "m the TCP moves along the handle's +x")
          .Number("turn_deg", &E::turn_deg, Range::Closed(-360.0, 360.0),
                  "degrees about the handle link's z (joint tasks), 0: pull instead")
          .Number("turn_step_deg", &E::turn_step_deg, Range::Closed(0.1, 25.0),
                  "degrees per control step")
          .String("handle_link", &E::handle_link, core::kNonEmpty,
                  "articulated link whose origin is the grasp point")
          .Bool("align_yaw", &E::align_yaw, "turn the TCP so the fingers close along grasp y")
          .Number("max_step", &E::max_step, step, "m per control step, free space")
          .Number("fine_step", &E::fine_step, step, "m per control step, near objects")
          .Number("reach_tolerance", &E::reach_tolerance, Range::Closed(1e-5, 0.1),
                  "m, a waypoint is reached within this")
          .Number("pregrasp_opening", &E::pregrasp_opening, Range::Closed(0.0, 1.0),
                  "m between the pads before closing; 0 = fully open")
          .Int("close_steps", &E::close_steps, 1, 1000, "control steps to close")
          .Int("release_steps", &E::release_steps, 1, 1000, "control steps to open")
          .Int("settle_steps", &E::settle_steps, 0, 1000,
               "steps a reached target may wait for the measured TCP")
          .Int("max_phase_steps", &E::max_phase_steps, 1, kMaxTaskSteps,
               "a phase taking longer ends the expert (a failure)")
          .Number("noise_std", &E::noise_std, Range::Closed(0.0, 0.05),
                  "m, Gaussian noise per translation component")
          .Number("rotation_noise_std", &E::rotation_noise_std, Range::Closed(0.0, 0.5),
                  "rad, Gaussian noise per rotation component");
  return list;
}

const FieldList<TaskSpec>& TaskFieldList() {
  static const FieldList<TaskSpec> list =
      FieldList<TaskSpec>()
          .String("name", &TaskSpec::name, core::kNonEmpty, "by convention the file's stem")
          .Required()
          .String("instruction", &TaskSpec::instruction, core::kAnyString,
                  "the prompt sent to the policy")
          .Required()
          .Array("objects", &TaskSpec::objects, ObjectFields(), "rigid objects")
          .Array("articulated", &TaskSpec::articulated, ArticulatedFields(),
                 "URDF multibodies with a fixed base")
          // Before `success`, whose references the names resolve.
          .Check([](const TaskSpec& t, const FieldScope& scope) {
            std::vector<std::string> names;
            auto add_name = [&](const std::string& key, const std::string& name) {
              for (const auto& n : names) {
                if (n == name) scope.Fail(key, "duplicate name '" + name + "'");
              }
              names.push_back(name);
            };
            for (size_t i = 0; i < t.objects.size(); ++i) {
              add_name("objects[" + std::to_string(i) + "].name", t.objects[i].spec.name);
            }
            for (size_t i = 0; i < t.articulated.size(); ++i) {
              add_name("articulated[" + std::to_string(i) + "].name", t.articulated[i].spec.name);
            }
          })
          .Number("spawn_clearance", &TaskSpec::spawn_clearance, Range::Closed(0.0, 1.0),
                  "m, least gap between the footprints of spawned things")
          .Struct("cameras", &TaskSpec::cameras, CameraFields())
          .Group("control", ControlFields(), "rates, solver, episode length")
          .Custom(
              "success",
              // Reads after objects and articulated, which its references name.
              [](const JsonPath& j, TaskSpec& t) { t.success = ReadSuccess(j, t, false); },
              [](const TaskSpec& t) { return SuccessToJson(t.success, false); }, {},
              "the success predicate (predicate.hpp)")
          .Required()
          .Check([](const TaskSpec& t, const FieldScope& scope) {
            // Reading checked it as it read; a task built in code is checked here.
            if (scope.json() == nullptr) {
              ValidateSuccess(t.success, t, scope.Child("success"), /*nested=*/false);
            }
          })
          .Struct("expert", &TaskSpec::expert, ExpertFieldList())
          .Custom<std::vector<cue::CueSpec>>(
              "cues", &TaskSpec::cues,
              [](const JsonPath& j, auto& cues) { cues = cue::ParseCueList(j); },
              [](const auto& cues) { return cue::CueListToJson(cues); },
              [](const auto& cues, const FieldScope& scope) {
                for (size_t i = 0; i < cues.size(); ++i) {
                  cue::ValidateCueSpec(
                      cues[i], scope.where() + ": " + scope.path() + "[" + std::to_string(i) + "]");
                }
              },
              "cue specs (cue_spec.hpp)")
          .Check([](const TaskSpec& t, const FieldScope& scope) {
            if (t.expert.stage_grasp_height_offsets.empty()) return;
            const size_t stages = ExpertStages(t.success).size();
            if (t.expert.stage_grasp_height_offsets.size() != stages) {
              scope.Fail("expert.grasp_height_offset",
                         std::to_string(t.expert.stage_grasp_height_offsets.size()) +
                             " offsets for " + std::to_string(stages) + " stages of the expert");
            }
          })
          .Check([](const TaskSpec& t, const FieldScope& scope) {
            // The expert grasps a joint stage's articulated object at expert.handle_link.
            for (const SuccessSpec* stage : ExpertStages(t.success)) {
              const ExpertRole role = ExpertRoleOf(*stage, t);
              if (role.plan != ExpertPlan::kJoint) continue;
              const int i = t.ArticulatedIndex(role.articulated);
              const auto urdf = core::ResolveResource(t.articulated[i].spec.urdf);
              const sim::RobotModel model = sim::LoadUrdf(urdf);
              bool found = false;
              for (const auto& link : model.links)
                found = found || link.name == t.expert.handle_link;
              if (!found) {
                const JsonPath* root = scope.json();
                const bool given = root == nullptr ||
                                   (root->Has("expert") && (*root)["expert"].Has("handle_link"));
                scope.Fail(given ? "expert.handle_link" : "expert.handle_link (default)",
                           "no link '" + t.expert.handle_link + "' in " + urdf.string());
              }
            }
          });
  return list;
}

}  // namespace

const core::FieldList<TaskSpec>& TaskFields() { return TaskFieldList(); }
const core::FieldList<ExpertSpec>& ExpertFields() { return ExpertFieldList(); }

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
  TaskSpec t = TaskFieldList().Read(JsonPath(json, source));
  t.source = source;
  return t;
}

TaskSpec LoadTask(const std::filesystem::path& path) {
  const auto resolved = core::ResolveResource(path);
  TaskSpec t = ParseTask(core::ReadJsonFile(resolved), resolved.string());
  t.source = resolved;
  return t;
}

Json TaskToJson(const TaskSpec& t) { return TaskFieldList().Write(t); }

void ValidateTask(const TaskSpec& task) {
  TaskFieldList().Validate(task,
                           task.source.empty() ? "task '" + task.name + "'" : task.source.string());
}

}  // namespace axisbench::task
