// The renderer and the cue agree (DESIGN.md): the cue's arrows meet where the renderer draws
// the TCP, measured from the pixels of both.

#include <gtest/gtest.h>

#include "axisbench/cue/axis_cue.hpp"
#include "axisbench/render/renderer.hpp"
#include "cue/arrow_measure.hpp"

namespace axisbench::cue {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kAgreementTolPx = 1.0;   // sphere centroid vs arrows' meeting point, pixels
constexpr double kMarkerRadiusM = 0.006;  // TCP marker sphere, metres
constexpr int kMarkerId = 5;

TEST(RenderCueAgreementTest, ArrowsMeetAtTheRenderedTcp) {
  core::VisualShape marker;
  marker.kind = core::ShapeKind::kSphere;
  marker.size = Vector3d::Constant(kMarkerRadiusM);
  marker.segment_id = kMarkerId;
  core::VisualModel model;
  model.shapes = {marker};
  render::Renderer renderer(model);

  const Vector3d p_tcp(0.55, -0.07, 0.16);
  core::VisualFrame frame;
  frame.X_WS = {core::Pose::Identity()};
  frame.X_WS[0].translation() = p_tcp;
  core::Camera front, wrist;
  front.intrinsics = core::Intrinsics::FromVerticalFov(45.0, 256, 256);
  front.X_WC = core::OrbitCamera({0.5, 0, 0.1}, 1.1, -20.0, 30.0);
  wrist.intrinsics = core::Intrinsics::FromVerticalFov(70.0, 256, 256);
  wrist.X_WC = core::LookAt(p_tcp + Vector3d(-0.05, 0.02, 0.2), p_tcp + Vector3d(0.05, 0, 0),
                            Vector3d::UnitX());
  for (const core::Camera& camera : {front, wrist}) {
    const render::RenderOutput out = renderer.Render(frame, camera, {.segmentation = true});
    Vector2d centroid = Vector2d::Zero();
    int n = 0;
    for (size_t i = 0; i < out.segmentation.size(); ++i) {
      if (out.segmentation[i] != kMarkerId) continue;
      centroid += Vector2d(double(i % 256), double(i / 256));
      ++n;
    }
    ASSERT_GT(n, 0);
    centroid /= n;

    const AxisCueResult cue = MakeAxisCue(camera, p_tcp, {});
    std::vector<testing::MeasuredArrow> arrows;
    for (int k = 0; k < 3; ++k) {
      if (cue.geometry.axes[k].status != AxisStatus::kDrawn) continue;
      arrows.push_back(testing::MeasureArrow(cue.image, k, centroid));
    }
    ASSERT_GE(arrows.size(), 2u);
    EXPECT_LE((testing::Intersection(arrows) - centroid).norm(), kAgreementTolPx);
  }
}

}  // namespace
}  // namespace axisbench::cue
