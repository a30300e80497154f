#include "axisbench/rollout/observer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "axisbench/core/resources.hpp"
#include "axisbench/cue/axis_cue.hpp"
#include "axisbench/cue/plucker.hpp"
#include "axisbench/cue/reticle.hpp"
#include "axisbench/cue/trace.hpp"
#include "axisbench/task/placement.hpp"
#include "common/matchers.hpp"

namespace axisbench::rollout {
namespace {

constexpr double kExactTol = 1e-6;  // float32 round trip of camera matrices (unitless / m)

class ObserverTest : public ::testing::Test {
 protected:
  ObserverTest()
      : task_(task::LoadTask(core::ResolveResource("tasks/pick_place_bowl.json"))),
        world_(task::MakeWorldSpec(task_),
               task::SimPlacement(task_, task::DefaultPlacement(task_))) {}
  task::TaskSpec task_;
  sim::World world_;
};

TEST_F(ObserverTest, ObservationHasTheDocumentedKeysShapesAndDtypes) {
  Observer observer(task_, world_.model().VisualModel());
  const Frame& f = observer.Observe(world_);
  const policy::Map obs = observer.ToPolicyObservation(f, world_);
  const int w = task_.cameras.front.intrinsics.width, h = task_.cameras.front.intrinsics.height;
  for (const char* key : {"observation/image", "observation/image_axis_cue"}) {
    const auto& a = obs.at(key).AsNdArray();
    EXPECT_EQ(a.dtype, "|u1") << key;
    EXPECT_EQ(a.shape, (std::vector<int64_t>{h, w, 3})) << key;
  }
  EXPECT_EQ(obs.at("observation/wrist_image").AsNdArray().dtype, "|u1");
  EXPECT_EQ(obs.at("observation/wrist_image_axis_cue").AsNdArray().shape.size(), 3u);
  const auto& state = obs.at("observation/state").AsNdArray();
  EXPECT_EQ(state.dtype, "<f4");
  EXPECT_EQ(state.shape, (std::vector<int64_t>{8}));
  EXPECT_EQ(obs.at("observation/joint_position").AsNdArray().shape, (std::vector<int64_t>{6}));
  EXPECT_EQ(obs.at("observation/image_intrinsics").AsNdArray().shape,
            (std::vector<int64_t>{3, 3}));
  EXPECT_EQ(obs.at("observation/wrist_image_extrinsics").AsNdArray().shape,
            (std::vector<int64_t>{4, 4}));
  EXPECT_EQ(obs.at("prompt").AsString(), task_.instruction);
  EXPECT_FALSE(obs.contains("privileged/bowl_pos"));
  // The state is [tcp_pos, tcp_axis_angle, fingers] of the world.
  const Eigen::MatrixXd s = obs.at("observation/state").AsNdArray().AsMatrix();
  EXPECT_TRUE(testing::EigenNear(Eigen::Vector3d(s.block<3, 1>(0, 0)),
                                 world_.TcpPose().translation(), kExactTol));
  // The exported K and T_cw are the cameras the cue used.
  EXPECT_TRUE(testing::EigenNear(obs.at("observation/image_intrinsics").AsNdArray().AsMatrix(),
                                 f.front.cue_camera.intrinsics.K(), kExactTol * 1000));
  EXPECT_TRUE(testing::EigenNear(obs.at("observation/wrist_image_extrinsics").AsNdArray().AsMatrix(),
                                 f.wrist.cue_camera.T_cw(), kExactTol));
}

TEST_F(ObserverTest, ZeroPerturbationCuesUseTheTrueCamerasAndAPerturbationIsFixedPerEpisode) {
  Observer observer(task_, world_.model().VisualModel());
  observer.SetEpisode(10.0, {}, 7);
  const Frame& f = observer.Observe(world_);
  EXPECT_EQ(f.front.cue_camera.X_WC.matrix(), f.front.camera.X_WC.matrix());
  EXPECT_EQ(f.wrist.cue_camera.X_WC.matrix(), f.wrist.camera.X_WC.matrix());
  ASSERT_EQ(observer.CueIndex("axis_cue"), 0);
  const core::Image cue = f.front.cues[0].image;
  EXPECT_EQ(cue, cue::MakeAxisCue(f.front.camera, f.ee_pos, cue::AxisCueConfig{}).image);
  // A 10 degree azimuth offset moves the front camera about the orbit target.
  Observer straight(task_, world_.model().VisualModel());
  EXPECT_GT((straight.FrontCamera().X_WC.translation() - f.front.camera.X_WC.translation()).norm(),
            0.1);

  cue::Perturbation p;
  p.rotation_deg = 6.0;
  p.translation_cm = 3.0;
  observer.SetEpisode(0.0, p, 7);
  const core::Pose X_LC0 = world_.LinkPose("wrist_camera").inverse() *
                           observer.Observe(world_).wrist.cue_camera.X_WC;
  const core::Pose X_front0 = observer.Observe(world_).front.cue_camera.X_WC;
  sim::Action a = sim::Action::Zero();
  a[0] = 0.03;
  world_.Step(a);
  const Frame& g = observer.Observe(world_);
  const core::Pose X_LC1 = world_.LinkPose("wrist_camera").inverse() * g.wrist.cue_camera.X_WC;
  // The wrist camera's mis-calibration is fixed relative to its mount; the front one in the
  // world.
  EXPECT_TRUE(testing::EigenNear(X_LC0.matrix(), X_LC1.matrix(), 1e-9));
  EXPECT_TRUE(testing::EigenNear(X_front0.matrix(), g.front.cue_camera.X_WC.matrix(), 0.0));
  EXPECT_NEAR((X_LC1.translation()).norm(), 0.03, 1e-9);
}

TEST_F(ObserverTest, PrivilegedKeysCarryObjectPoses) {
  ObservationConfig config;
  config.privileged = true;
  config.cues = false;
  Observer observer(task_, world_.model().VisualModel(), config);
  const policy::Map obs = observer.ToPolicyObservation(observer.Observe(world_), world_);
  const int bowl = world_.ObjectIndex("bowl");
  EXPECT_TRUE(testing::EigenNear(Eigen::Vector3d(obs.at("privileged/bowl_pos").AsNdArray().AsMatrix()),
                                 world_.ObjectPose(bowl).translation(), kExactTol));
  EXPECT_FALSE(obs.contains("observation/image_axis_cue"));
}

std::vector<cue::CueSpec> Presets(std::initializer_list<const char*> names) {
  std::vector<cue::CueSpec> out;
  for (const char* n : names) out.push_back(*cue::BuiltinCue(n));
  return out;
}

TEST_F(ObserverTest, EveryCueTypeReachesTheObservationWithItsShapeAndDtype) {
  ObservationConfig config;
  config.cue_list =
      Presets({"axis_cue", "reticle", "trace", "plucker", "axis_overlay", "plucker_64"});
  Observer observer(task_, world_.model().VisualModel(), config);
  const Frame& f = observer.Observe(world_);
  const policy::Map obs = observer.ToPolicyObservation(f, world_);
  const int64_t w = task_.cameras.front.intrinsics.width, h = task_.cameras.front.intrinsics.height;
  for (const char* view : {"observation/image", "observation/wrist_image"}) {
    for (const char* name : {"_axis_cue", "_reticle", "_trace", "_axis_overlay"}) {
      const auto& a = obs.at(std::string(view) + name).AsNdArray();
      EXPECT_EQ(a.dtype, "|u1") << view << name;
      EXPECT_EQ(a.shape, (std::vector<int64_t>{h, w, 3})) << view << name;
    }
    const auto& p = obs.at(std::string(view) + "_plucker").AsNdArray();
    EXPECT_EQ(p.dtype, "<f4");
    EXPECT_EQ(p.shape, (std::vector<int64_t>{h, w, 6}));
    // A cue with its own resolution travels at it, whatever the view's size.
    const auto& p64 = obs.at(std::string(view) + "_plucker_64").AsNdArray();
    EXPECT_EQ(p64.dtype, "<f4");
    EXPECT_EQ(p64.shape, (std::vector<int64_t>{64, 64, 6}));
    EXPECT_EQ(p64.data.size(), 64u * 64u * 6u * sizeof(float));
  }
  // The plucker rays are those of the exported (cue) camera, bit for bit, also when the
  // episode's calibration is perturbed.
  std::vector<float> rays;
  cue::ComputePluckerRays(f.wrist.cue_camera, &rays);
  EXPECT_EQ(f.wrist.cues[observer.CueIndex("plucker")].values, rays);
  Observer perturbed(task_, world_.model().VisualModel(), config);
  cue::Perturbation p;
  p.rotation_deg = 3.0;
  p.focal_pct = 5.0;
  perturbed.SetEpisode(0.0, p, 11);
  const Frame& g = perturbed.Observe(world_);
  ASSERT_NE(g.front.cue_camera.intrinsics.fx, g.front.camera.intrinsics.fx);
  cue::ComputePluckerRays(g.front.cue_camera, &rays);
  EXPECT_EQ(g.front.cues[perturbed.CueIndex("plucker")].values, rays);
  cue::ComputePluckerRays(cue::PluckerGridCamera(g.front.cue_camera, 64), &rays);
  EXPECT_EQ(g.front.cues[perturbed.CueIndex("plucker_64")].values, rays);
  const policy::Map pobs = perturbed.ToPolicyObservation(g, world_);
  EXPECT_TRUE(testing::EigenNear(pobs.at("observation/image_intrinsics").AsNdArray().AsMatrix(),
                                 g.front.cue_camera.intrinsics.K(), 1e-3));
  // The overlay is the RGB where the concat cue is black.
  const core::Image& concat = f.front.cues[0].image;
  const core::Image& overlay = f.front.cues[observer.CueIndex("axis_overlay")].image;
  for (size_t i = 0; i < concat.data.size(); i += 3) {
    if (concat.data[i] | concat.data[i + 1] | concat.data[i + 2]) continue;
    ASSERT_EQ(overlay.data[i], f.front.rgb.data[i]);
  }
}

TEST_F(ObserverTest, DepthIsRenderedOnlyWhenACueNeedsIt) {
  Observer plain(task_, world_.model().VisualModel());
  EXPECT_TRUE(plain.Observe(world_).front.depth.empty());
  ObservationConfig config;
  config.cue_list = Presets({"reticle"});
  Observer with_reticle(task_, world_.model().VisualModel(), config);
  const Frame& f = with_reticle.Observe(world_);
  EXPECT_EQ(f.front.depth.size(), f.front.rgb.data.size() / 3);
  EXPECT_EQ(f.wrist.depth.size(), f.wrist.rgb.data.size() / 3);
}

// ObservationKeys is what a policy may ask for: exactly the keys an observation carries (the
// episode runner adds the step and episode keys), for a task with an articulated object too.
TEST_F(ObserverTest, ObservationKeysAreTheKeysAnObservationCarries) {
  const task::TaskSpec drawer = task::LoadTask(core::ResolveResource("tasks/open_drawer.json"));
  sim::World world(task::MakeWorldSpec(drawer),
                   task::SimPlacement(drawer, task::DefaultPlacement(drawer)));
  ObservationConfig config;
  config.privileged = true;
  config.cue_list = Presets({"axis_cue", "plucker_64"});
  Observer observer(drawer, world.model().VisualModel(), config);
  std::set<std::string> carried = {config.step_key, config.episode_key};
  for (const auto& [key, value] : observer.ToPolicyObservation(observer.Observe(world), world)) {
    carried.insert(key);
  }
  const std::vector<std::string> keys = ObservationKeys(drawer, world.model(), config);
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()), carried);
  EXPECT_EQ(keys.size(), carried.size());  // each once
  EXPECT_TRUE(std::any_of(keys.begin(), keys.end(), [](const std::string& k) {
    return k.rfind("privileged/cabinet/", 0) == 0;  // the drawer's joint
  }));
  config.wrist = false;
  config.cameras = false;
  for (const std::string& k : ObservationKeys(drawer, world.model(), config)) {
    EXPECT_EQ(k.find("wrist"), std::string::npos) << k;
    EXPECT_EQ(k.find("trinsics"), std::string::npos) << k;
  }
}

// An observer narrowed to the keys a policy reads sends those alone, with the values the full
// observation has for them at every step, and renders only the views those keys need.
TEST_F(ObserverTest, AnObserverNarrowedToKeysSendsThoseAloneAndRendersOnlyWhatTheyNeed) {
  ObservationConfig full;
  full.cue_list = Presets({"axis_cue", "trace", "reticle", "plucker_64"});
  struct Case {
    std::vector<std::string> keys;
    bool front_rendered, wrist_rendered, depth;
    bool render_unsent = false;
  };
  const std::vector<Case> cases = {
      // A front-RGB policy with its AxisGuide cue and the trace (which reads the TCP history).
      {{"observation/image", "observation/image_axis_cue", "observation/image_trace",
        "observation/state"}, true, false, false},
      // The wrist's reticle needs the wrist's depth; the front's intrinsics need no render.
      {{"observation/wrist_image_reticle", "observation/image_intrinsics", "prompt"}, false, true,
       true},
      // Rays and proprioception: nothing is rendered.
      {{"observation/wrist_image_plucker_64", "observation/joint_position"}, false, false, false},
      // For a video: everything is rendered and computed, and only the keys are sent.
      {{"observation/state"}, true, true, true, true},
  };
  for (const Case& c : cases) {
    ObservationConfig narrow = full;
    narrow.keys = c.keys;
    narrow.render_unsent = c.render_unsent;
    sim::World world(task::MakeWorldSpec(task_),
                     task::SimPlacement(task_, task::DefaultPlacement(task_)));
    Observer all(task_, world.model().VisualModel(), full);
    Observer some(task_, world.model().VisualModel(), narrow);
    all.SetEpisode(5.0, {}, 3);
    some.SetEpisode(5.0, {}, 3);
    sim::Action a = sim::Action::Zero();
    a[0] = 0.01;
    a[1] = 0.02;
    for (int t = 0; t < 4; ++t) {
      const Frame& full_frame = all.Observe(world);
      const policy::Map expected = all.ToPolicyObservation(full_frame, world);
      const Frame& f = some.Observe(world);
      const policy::Map got = some.ToPolicyObservation(f, world);
      std::set<std::string> sent;
      for (const auto& [key, value] : got) {
        sent.insert(key);
        EXPECT_EQ(value, expected.at(key)) << key << " at step " << t;
      }
      EXPECT_EQ(sent, std::set<std::string>(c.keys.begin(), c.keys.end()));
      EXPECT_EQ(f.front.rgb.height > 0, c.front_rendered) << c.keys.front();
      EXPECT_EQ(f.wrist.rgb.height > 0, c.wrist_rendered) << c.keys.front();
      EXPECT_EQ(!f.front.depth.empty() || !f.wrist.depth.empty(), c.depth) << c.keys.front();
      EXPECT_FALSE(some.Sends("observation/step"));
      if (c.render_unsent) {
        EXPECT_EQ(f.wrist.cues[some.CueIndex("axis_cue")].image,
                  full_frame.wrist.cues[all.CueIndex("axis_cue")].image);
      }
      world.Step(a);
    }
  }
}

// In the rendered scene the reticle runs from the TCP's pixel to where the rendered depth
// shows the surface under the gripper.
TEST_F(ObserverTest, ReticleEndsWhereTheRenderedDepthShowsTheScene) {
  constexpr double kStartTolPx = 1.0;   // pixels
  constexpr double kDepthTolM = 0.005;  // end point's camera z vs rendered depth, m
  ObservationConfig config;
  config.cue_list = Presets({"reticle"});
  Observer observer(task_, world_.model().VisualModel(), config);
  const Frame& f = observer.Observe(world_);
  const cue::ReticleCueConfig rc;
  for (const View* v : {&f.front, &f.wrist}) {
    const cue::ReticleGeometry g = cue::ComputeReticleGeometry(
        v->cue_camera, world_.TcpPose(), v->depth, f.gripper_opening, rc);
    ASSERT_TRUE(g.hit);
    EXPECT_LE((g.start_px - *v->cue_camera.Project(f.ee_pos)).norm(), kStartTolPx);
    const long u = std::lround(g.end_px.x()), px_v = std::lround(g.end_px.y());
    const float d = v->depth[px_v * v->rgb.width + u];
    const double z = (v->cue_camera.T_cw() * g.end_W.homogeneous())(2);
    EXPECT_NEAR(z, d, kDepthTolM);
    // Home pose: the TCP points down, so the reticle ends below it, on or above the table.
    EXPECT_LT(g.end_W.z(), f.ee_pos.z());
    EXPECT_GT(g.end_W.z(), -kDepthTolM);
    // The drawn cue is this geometry, in the open gripper's colour.
    core::Image drawn;
    cue::DrawReticle(g, rc, &drawn);
    EXPECT_EQ(drawn, v->cues[0].image);
    EXPECT_EQ(g.rgb, rc.open_rgb);
  }
}

TEST_F(ObserverTest, TraceFollowsTheTcpOverTheLastStepsOfTheEpisode) {
  ObservationConfig config;
  config.cue_list = Presets({"trace"});
  Observer observer(task_, world_.model().VisualModel(), config);
  observer.SetEpisode(0.0, {}, 1);
  std::vector<Eigen::Vector3d> visited;
  sim::Action a = sim::Action::Zero();
  a[1] = 0.02;
  for (int t = 0; t < 14; ++t) {
    visited.push_back(world_.TcpPose().translation());
    observer.Observe(world_);
    world_.Step(a);
  }
  const Frame& f = observer.Observe(world_);
  visited.push_back(world_.TcpPose().translation());
  core::Image expected;
  cue::DrawTrace(f.front.cue_camera, visited, cue::TraceCueConfig{}, &expected);
  EXPECT_EQ(f.front.cues[0].image, expected);
  // A new episode starts a new trace: one dot.
  observer.SetEpisode(0.0, {}, 1);
  const Frame& g = observer.Observe(world_);
  cue::DrawTrace(g.front.cue_camera, std::vector<Eigen::Vector3d>{world_.TcpPose().translation()},
                 cue::TraceCueConfig{}, &expected);
  EXPECT_EQ(g.front.cues[0].image, expected);
}

}  // namespace
}  // namespace axisbench::rollout
