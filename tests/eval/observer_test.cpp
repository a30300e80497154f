#include "axisbench/eval/observer.hpp"

#include <gtest/gtest.h>

#include "axisbench/core/resources.hpp"
#include "axisbench/task/placement.hpp"
#include "common/matchers.hpp"

namespace axisbench::eval {
namespace {

constexpr double kExactTol = 1e-6;  // float32 round trip of camera matrices (unitless / m)

class ObserverTest : public ::testing::Test {
 protected:
  ObserverTest()
      : task_(task::LoadTask(core::ResolveResource("tasks/pick_place_bowl.json"))),
        world_(task::MakeWorldSpec(task_, task::DefaultPlacement(task_))) {}
  task::TaskSpec task_;
  sim::World world_;
};

TEST_F(ObserverTest, ObservationHasTheDocumentedKeysShapesAndDtypes) {
  Observer observer(task_, world_);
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
  Observer observer(task_, world_);
  observer.SetEpisode(10.0, {}, 7);
  const Frame& f = observer.Observe(world_);
  EXPECT_EQ(f.front.cue_camera.X_WC.matrix(), f.front.camera.X_WC.matrix());
  EXPECT_EQ(f.wrist.cue_camera.X_WC.matrix(), f.wrist.camera.X_WC.matrix());
  const core::Image cue = f.front.cue;
  EXPECT_EQ(cue, cue::MakeAxisCue(f.front.camera, f.ee_pos, observer.config().cue).image);
  // A 10 degree azimuth offset moves the front camera about the orbit target.
  Observer straight(task_, world_);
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
  Observer observer(task_, world_, config);
  const policy::Map obs = observer.ToPolicyObservation(observer.Observe(world_), world_);
  const int bowl = world_.ObjectIndex("bowl");
  EXPECT_TRUE(testing::EigenNear(Eigen::Vector3d(obs.at("privileged/bowl_pos").AsNdArray().AsMatrix()),
                                 world_.ObjectPose(bowl).translation(), kExactTol));
  EXPECT_FALSE(obs.contains("observation/image_axis_cue"));
}

}  // namespace
}  // namespace axisbench::eval
