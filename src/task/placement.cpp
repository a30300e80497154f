#include "axisbench/task/placement.hpp"

#include <cmath>

#include "axisbench/core/error.hpp"

namespace axisbench::task {
namespace {

constexpr int kMaxSpawnAttempts = 1000;

double Radians(double deg) { return deg * M_PI / 180.0; }

Placement Draw(const Spawn& spawn, core::Rng& rng) {
  Placement p;
  if (spawn.regions.empty()) {
    p.xy = *spawn.default_xy;
    p.yaw = Radians(spawn.default_yaw_deg);
    return p;
  }
  p.region = rng.UniformInt(0, static_cast<int>(spawn.regions.size()) - 1);
  const SpawnRegion& r = spawn.regions[p.region];
  for (int k = 0; k < 2; ++k) {
    p.xy[k] = r.center[k] + r.extent[k] * (rng.Uniform() - 0.5);
  }
  p.yaw = Radians(r.yaw_deg[0] + (r.yaw_deg[1] - r.yaw_deg[0]) * rng.Uniform());
  return p;
}

Placement Default(const Spawn& spawn) {
  Placement p;
  if (spawn.default_xy) {
    p.xy = *spawn.default_xy;
    p.yaw = Radians(spawn.default_yaw_deg);
  } else {
    const SpawnRegion& r = spawn.regions.front();
    p.xy = r.center;
    p.yaw = Radians(0.5 * (r.yaw_deg[0] + r.yaw_deg[1]));
    p.region = 0;
  }
  return p;
}

}  // namespace

double FootprintRadius(const sim::ObjectSpec& o) {
  switch (o.shape) {
    case sim::ObjectShape::kBox:
    case sim::ObjectShape::kBasket:
      return 0.5 * o.size.head<2>().norm();
    case sim::ObjectShape::kPot:
      return o.size.x() + sim::kPotHandleLength - 0.5 * o.size.y();  // the handles
    case sim::ObjectShape::kMoka:
      return 1.5 * o.size.x() - 0.01;  // the handle (objects.cpp)
    case sim::ObjectShape::kCylinder:
    case sim::ObjectShape::kSphere:
    case sim::ObjectShape::kBowl:
    case sim::ObjectShape::kPlate:
    case sim::ObjectShape::kLid:
      return o.size.x();
  }
  return 0.0;
}

double ObjectHeight(const sim::ObjectSpec& o) {
  switch (o.shape) {
    case sim::ObjectShape::kSphere:
      return 2 * o.size.x();
    case sim::ObjectShape::kLid:
      return o.size.z() + sim::kLidKnobHeightFraction * o.size.x();
    default:
      return o.size.z();
  }
}

bool Interior(const sim::ObjectSpec& o, ContainerInterior* out) {
  ContainerInterior c;
  switch (o.shape) {
    case sim::ObjectShape::kBasket:
      c.rectangular = true;
      c.half_extent = 0.5 * o.size.head<2>() - Eigen::Vector2d::Constant(sim::kBasketWall);
      c.floor = sim::kBasketWall;
      break;
    case sim::ObjectShape::kPot:
    case sim::ObjectShape::kBowl:
      c.radius = o.size.x() - o.size.y();
      c.floor = o.size.y();
      break;
    default:
      return false;
  }
  c.rim = o.size.z();
  *out = c;
  return true;
}

InitialPlacement SampleInitialPlacement(const TaskSpec& task, core::Rng& rng) {
  std::vector<double> radii;
  for (const auto& o : task.objects) radii.push_back(FootprintRadius(o.spec));
  for (const auto& a : task.articulated) radii.push_back(a.footprint_radius);
  for (int attempt = 0; attempt < kMaxSpawnAttempts; ++attempt) {
    InitialPlacement p;
    std::vector<Eigen::Vector2d> xy;
    for (const auto& o : task.objects) {
      p.objects.push_back(Draw(o.spawn, rng));
      xy.push_back(p.objects.back().xy);
    }
    for (const auto& a : task.articulated) {
      p.articulated.push_back(Draw(a.spawn, rng));
      xy.push_back(p.articulated.back().xy);
    }
    bool apart = true;
    for (size_t i = 0; i < xy.size() && apart; ++i) {
      for (size_t k = 0; k < i && apart; ++k) {
        apart = (xy[i] - xy[k]).norm() >= radii[i] + radii[k] + task.spawn_clearance;
      }
    }
    if (apart) return p;
  }
  throw InputError(task.source.string() + ": spawn: no placement keeps every footprint " +
                   std::to_string(task.spawn_clearance) + " m apart after " +
                   std::to_string(kMaxSpawnAttempts) + " draws; widen or separate the regions");
}

InitialPlacement DefaultPlacement(const TaskSpec& task) {
  InitialPlacement p;
  for (const auto& o : task.objects) p.objects.push_back(Default(o.spawn));
  for (const auto& a : task.articulated) p.articulated.push_back(Default(a.spawn));
  return p;
}

sim::WorldSpec MakeWorldSpec(const TaskSpec& task) {
  sim::WorldSpec w;
  w.physics = task.physics;
  for (const auto& o : task.objects) w.objects.push_back(o.spec);
  for (const auto& a : task.articulated) w.articulated.push_back(a.spec);
  return w;
}

sim::Placement SimPlacement(const TaskSpec& task, const InitialPlacement& placement) {
  if (placement.objects.size() != task.objects.size() ||
      placement.articulated.size() != task.articulated.size()) {
    throw InputError("placement for task '" + task.name + "' has " +
                     std::to_string(placement.objects.size()) + " objects and " +
                     std::to_string(placement.articulated.size()) +
                     " articulated objects; the task has " + std::to_string(task.objects.size()) +
                     " and " + std::to_string(task.articulated.size()));
  }
  sim::Placement p;
  for (const auto& o : placement.objects) p.objects.push_back({o.xy, o.yaw});
  for (const auto& a : placement.articulated) p.articulated.push_back({a.xy, a.yaw});
  return p;
}

}  // namespace axisbench::task
