#include "axisbench/render/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "axisbench/core/error.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/render/bench.hpp"
#include "common/matchers.hpp"
#include "render/render_fixture.hpp"

namespace axisbench::render {
namespace {

using core::Camera;
using core::Intrinsics;
using core::ShapeKind;
using Eigen::Vector2d;
using Eigen::Vector3d;
using testing::Shape;
using testing::SharedContext;
using testing::Translation;

constexpr double kCentroidTolPx = 1.0;  // sphere mask centroid vs pinhole projection, pixels
// Mean of those offsets over one view's spheres, pixels: catches a half-pixel convention
// error that the per-sphere bound lets through (measured about 0.01 px on llvmpipe).
constexpr double kCentroidBiasTolPx = 0.15;
constexpr double kDepthTolM = 1e-4;  // rendered vs analytic depth, metres
constexpr double kNdcTol = 1e-12;    // projection matrix arithmetic, NDC units
constexpr int kColourTol = 1;        // 8-bit rounding of shaded colours, levels

struct Mask {
  int count = 0;
  Vector2d centroid = Vector2d::Zero();  // (column, row), pixels
};

std::map<int32_t, Mask> MasksOf(const RenderOutput& out) {
  std::map<int32_t, Mask> masks;
  const int w = out.rgb.width;
  for (size_t i = 0; i < out.segmentation.size(); ++i) {
    const int32_t id = out.segmentation[i];
    if (id == kBackgroundSegment) continue;
    Mask& m = masks[id];
    m.centroid += Vector2d(static_cast<double>(i % w), static_cast<double>(i / w));
    ++m.count;
  }
  for (auto& [id, m] : masks) m.centroid /= m.count;
  return masks;
}

// Spheres of `radius` at random points of `box_lo`..`box_hi` that `camera` sees fully inside
// the image and apart from each other in it (so no mask touches the border or another mask).
std::vector<Vector3d> VisibleSpherePoints(const Camera& camera, const Vector3d& box_lo,
                                          const Vector3d& box_hi, double radius, int wanted,
                                          uint64_t seed) {
  constexpr double kBorderPx = 12.0;      // keep masks clear of the image border, pixels
  constexpr double kSeparationPx = 14.0;  // between projected centres, pixels
  core::Rng rng(seed);
  std::vector<Vector3d> points;
  std::vector<Vector2d> pixels;
  for (int tries = 0; tries < 10000 && static_cast<int>(points.size()) < wanted; ++tries) {
    const Vector3d p(rng.Uniform(box_lo.x(), box_hi.x()), rng.Uniform(box_lo.y(), box_hi.y()),
                     rng.Uniform(box_lo.z(), box_hi.z()));
    const auto uv = camera.Project(p);
    if (!uv) continue;
    const Eigen::Vector4d p_C = camera.T_cw() * p.homogeneous();
    const double r_px = camera.intrinsics.fx * radius / p_C.z();
    const double border = kBorderPx + r_px;
    if (uv->x() < border || uv->y() < border || uv->x() > camera.intrinsics.width - border ||
        uv->y() > camera.intrinsics.height - border) {
      continue;
    }
    bool apart = true;
    for (const Vector2d& q : pixels) apart = apart && (q - *uv).norm() > kSeparationPx + 2 * r_px;
    if (!apart) continue;
    points.push_back(p);
    pixels.push_back(*uv);
  }
  return points;
}

void ExpectSphereCentroidsOnProjections(const Camera& camera, const Vector3d& lo,
                                        const Vector3d& hi, double radius, uint64_t seed) {
  constexpr int kSpheres = 12;
  const std::vector<Vector3d> points = VisibleSpherePoints(camera, lo, hi, radius, kSpheres, seed);
  ASSERT_EQ(static_cast<int>(points.size()), kSpheres);
  core::VisualModel model;
  core::VisualFrame frame;
  for (size_t i = 0; i < points.size(); ++i) {
    model.shapes.push_back(Shape(ShapeKind::kSphere, Vector3d::Constant(radius), 1 + int(i)));
    frame.X_WS.push_back(Translation(points[i]));
  }
  Renderer renderer(SharedContext(), model);
  const RenderOutput out = renderer.Render(frame, camera, {.segmentation = true});
  const auto masks = MasksOf(out);
  ASSERT_EQ(masks.size(), points.size());
  Vector2d bias = Vector2d::Zero();
  for (size_t i = 0; i < points.size(); ++i) {
    const Mask& m = masks.at(1 + int(i));
    EXPECT_GE(m.count, 4) << "sphere " << i;
    const Vector2d expected = *camera.Project(points[i]);
    EXPECT_LE((m.centroid - expected).norm(), kCentroidTolPx)
        << "sphere " << i << " centroid " << m.centroid.transpose() << " projection "
        << expected.transpose();
    bias += (m.centroid - expected) / static_cast<double>(points.size());
  }
  EXPECT_LE(bias.cwiseAbs().maxCoeff(), kCentroidBiasTolPx) << "mean offset " << bias.transpose();
}

TEST(ClipFromCameraTest, MapsPixelsToNdcAndDepthRange) {
  Intrinsics in;
  in.fx = 300.0;
  in.fy = 280.0;
  in.cx = 150.3;
  in.cy = 101.7;
  in.width = 320;
  in.height = 200;
  constexpr double kNear = 0.05, kFar = 7.0;
  const Eigen::Matrix4d P = ClipFromCamera(in, kNear, kFar);
  core::Rng rng(3);
  for (int i = 0; i < 50; ++i) {
    const Vector3d p_C(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(kNear, kFar));
    const Eigen::Vector4d clip = P * p_C.homogeneous();
    const double u = in.fx * p_C.x() / p_C.z() + in.cx, v = in.fy * p_C.y() / p_C.z() + in.cy;
    EXPECT_NEAR(clip.x() / clip.w(), (2 * u + 1) / in.width - 1, kNdcTol);
    EXPECT_NEAR(clip.y() / clip.w(), (2 * v + 1) / in.height - 1, kNdcTol);
  }
  const Eigen::Vector4d near_clip = P * Eigen::Vector4d(0, 0, kNear, 1);
  const Eigen::Vector4d far_clip = P * Eigen::Vector4d(0, 0, kFar, 1);
  EXPECT_NEAR(near_clip.z() / near_clip.w(), -1.0, kNdcTol);
  EXPECT_NEAR(far_clip.z() / far_clip.w(), 1.0, kNdcTol);
}

TEST(RendererTest, SphereCentroidsMatchProjectionFromFrontCameras) {
  constexpr double kRadius = 0.008;  // metres: about 2.5 px at 1 m, perspective bias << 0.1 px
  for (double azimuth_deg : {-40.0, -20.0, 0.0, 20.0, 40.0}) {
    SCOPED_TRACE("azimuth " + std::to_string(azimuth_deg));
    Camera camera;
    camera.intrinsics = Intrinsics::FromVerticalFov(45.0, 256, 256);
    camera.X_WC = core::OrbitCamera({0.5, 0.0, 0.1}, 1.0, azimuth_deg, 30.0);
    ExpectSphereCentroidsOnProjections(camera, {0.2, -0.3, 0.0}, {0.8, 0.3, 0.3}, kRadius,
                                       100 + static_cast<uint64_t>(azimuth_deg + 50));
  }
}

TEST(RendererTest, SphereCentroidsMatchProjectionFromWristCamera) {
  constexpr double kRadius = 0.005;  // metres: about 3 px at 0.3 m
  Camera camera;
  camera.intrinsics = Intrinsics::FromVerticalFov(70.0, 256, 256);
  camera.X_WC = core::LookAt({0.5, 0.05, 0.35}, {0.55, 0.0, 0.0}, Vector3d::UnitX());
  ExpectSphereCentroidsOnProjections(camera, {0.4, -0.12, 0.0}, {0.7, 0.12, 0.1}, kRadius, 7);
}

TEST(RendererTest, SphereCentroidsMatchProjectionWithOffCentreNonSquareIntrinsics) {
  constexpr double kRadius = 0.008;  // metres
  Camera camera;
  camera.intrinsics.fx = 330.0;
  camera.intrinsics.fy = 300.0;
  camera.intrinsics.cx = 141.25;
  camera.intrinsics.cy = 109.6;
  camera.intrinsics.width = 320;
  camera.intrinsics.height = 200;
  camera.X_WC = core::OrbitCamera({0.5, 0.0, 0.1}, 1.1, 10.0, 25.0);
  ExpectSphereCentroidsOnProjections(camera, {0.2, -0.4, 0.0}, {0.8, 0.4, 0.3}, kRadius, 21);
}

// A box seen by a tilted camera: every pixel on its +x face has the analytic depth of the
// ray-plane intersection, and the segmentation says which shape each pixel shows.
TEST(RendererTest, DepthAtBoxFaceIsAnalyticAndSegmentationMatches) {
  constexpr int kBoxId = 7, kBallId = 9;
  const Vector3d centre(0.5, 0.0, 0.1), size(0.2, 0.3, 0.2);
  core::VisualModel model;
  model.shapes = {Shape(ShapeKind::kBox, size, kBoxId),
                  Shape(ShapeKind::kSphere, Vector3d::Constant(0.03), kBallId)};
  core::VisualFrame frame;
  frame.X_WS = {Translation(centre), Translation({0.5, 0.0, 0.3})};
  Camera camera;
  camera.intrinsics = Intrinsics::FromVerticalFov(50.0, 200, 160);
  camera.X_WC = core::LookAt({1.3, 0.25, 0.35}, centre);

  Renderer renderer(SharedContext(), model);
  const RenderOutput out = renderer.Render(frame, camera, {.depth = true, .segmentation = true});
  ASSERT_EQ(out.depth.size(), 200u * 160u);
  ASSERT_EQ(out.segmentation.size(), out.depth.size());

  const double face_x = centre.x() + 0.5 * size.x();
  const Eigen::Matrix3d R = camera.X_WC.linear();
  const Vector3d eye = camera.X_WC.translation();
  constexpr double kEdgeMarginM = 0.005;  // skip pixels within 5 mm of the face's edges
  int face_pixels = 0, background_pixels = 0;
  for (int v = 0; v < 160; ++v) {
    for (int u = 0; u < 200; ++u) {
      const size_t i = static_cast<size_t>(v) * 200 + u;
      const Vector3d d_C((u - camera.intrinsics.cx) / camera.intrinsics.fx,
                         (v - camera.intrinsics.cy) / camera.intrinsics.fy, 1.0);
      const Vector3d d_W = R * d_C;  // camera z grows by 1 per unit of d_W
      const double t = (face_x - eye.x()) / d_W.x();
      const Vector3d hit = eye + t * d_W;
      const bool on_face = t > 0 &&
                           std::abs(hit.y() - centre.y()) < 0.5 * size.y() - kEdgeMarginM &&
                           std::abs(hit.z() - centre.z()) < 0.5 * size.z() - kEdgeMarginM;
      // The ball sits above the box; keep to pixels it cannot cover.
      if (on_face && out.segmentation[i] != kBallId) {
        ++face_pixels;
        EXPECT_EQ(out.segmentation[i], kBoxId) << "pixel " << u << "," << v;
        EXPECT_NEAR(out.depth[i], t, kDepthTolM) << "pixel " << u << "," << v;
      }
      if (out.segmentation[i] == kBackgroundSegment) {
        ++background_pixels;
        EXPECT_EQ(out.depth[i], kBackgroundDepth);
      }
    }
  }
  EXPECT_GT(face_pixels, 1000);
  EXPECT_GT(background_pixels, 1000);
  // The ball's centre pixel shows the ball at its front surface's depth.
  const Vector2d ball_px = *camera.Project({0.5, 0.0, 0.3});
  const size_t ball_i = static_cast<size_t>(std::lround(ball_px.y())) * 200 +
                        static_cast<size_t>(std::lround(ball_px.x()));
  EXPECT_EQ(out.segmentation[ball_i], kBallId);
  const double ball_z = (camera.T_cw() * Eigen::Vector4d(0.5, 0.0, 0.3, 1.0)).z();
  EXPECT_LT(out.depth[ball_i], ball_z);
  EXPECT_GT(out.depth[ball_i], ball_z - 0.03 * 1.05);
}

TEST(RendererTest, BackgroundColourAndLambertShading) {
  RendererOptions options;
  options.background_rgb = {0.2f, 0.4f, 0.6f};
  options.light_direction_W = Vector3d(0, 0, 1);  // straight from above
  options.ambient = 0.3f;
  options.diffuse = 0.7f;
  const Eigen::Vector4f white(1, 1, 1, 1);
  core::VisualModel model;
  model.shapes = {Shape(ShapeKind::kBox, {0.2, 0.2, 0.2}, 1, white)};
  core::VisualFrame frame;
  frame.X_WS = {Translation({0, 0, 0})};
  Camera camera;
  camera.intrinsics = Intrinsics::FromVerticalFov(40.0, 128, 128);
  camera.X_WC = core::OrbitCamera({0, 0, 0}, 1.0, 0.0, 45.0);  // sees the top and the +x face
  Renderer renderer(SharedContext(), model, options);
  const RenderOutput out = renderer.Render(frame, camera);
  const uint8_t* corner = out.rgb.Pixel(0, 0);
  EXPECT_NEAR(corner[0], 0.2 * 255, kColourTol);
  EXPECT_NEAR(corner[1], 0.4 * 255, kColourTol);
  EXPECT_NEAR(corner[2], 0.6 * 255, kColourTol);
  // Top face: fully lit (ambient + diffuse = 1); +x face: light grazes it, ambient only.
  const Vector2d top = *camera.Project({0, 0, 0.1});
  const Vector2d side = *camera.Project({0.1, 0, 0.0});
  const uint8_t* top_px = out.rgb.Pixel(int(std::lround(top.x())), int(std::lround(top.y())));
  const uint8_t* side_px = out.rgb.Pixel(int(std::lround(side.x())), int(std::lround(side.y())));
  EXPECT_NEAR(top_px[0], 255, kColourTol);
  EXPECT_NEAR(side_px[0], 0.3 * 255, kColourTol);
  EXPECT_EQ(side_px[0], side_px[2]);  // grey stays grey: channels in RGB order
}

TEST(RendererTest, ChannelsAreInRgbOrderAndRowZeroIsTop) {
  core::VisualModel model;
  model.shapes = {Shape(ShapeKind::kBox, {0.1, 0.1, 0.1}, 1, {1, 0, 0, 1})};
  core::VisualFrame frame;
  frame.X_WS = {Translation({0, 0, 0.5})};  // above the optical axis
  Camera camera;
  camera.intrinsics = Intrinsics::FromVerticalFov(60.0, 64, 64);
  camera.X_WC = core::LookAt({2, 0, 0}, {0, 0, 0});
  RendererOptions options;
  options.background_rgb = {0, 0, 0};
  Renderer renderer(SharedContext(), model, options);
  const RenderOutput out = renderer.Render(frame, camera);
  const Vector2d px = *camera.Project({0, 0, 0.5});
  ASSERT_LT(px.y(), 32.0);  // upper half of the image
  const uint8_t* p = out.rgb.Pixel(int(std::lround(px.x())), int(std::lround(px.y())));
  EXPECT_GT(p[0], 0);
  EXPECT_EQ(p[1], 0);
  EXPECT_EQ(p[2], 0);
  const uint8_t* mirrored = out.rgb.Pixel(int(std::lround(px.x())), 63 - int(std::lround(px.y())));
  EXPECT_EQ(mirrored[0], 0);
}

TEST(RendererTest, DeterministicAcrossCallsInstancesAndContexts) {
  const auto scene = MakeSyntheticBenchScene(4);
  const auto& obs = scene.stream[1];
  const RenderRequest all{.depth = true, .segmentation = true};
  Renderer a(SharedContext(), scene.model);
  Renderer b(SharedContext(), scene.model);
  Renderer c(scene.model);  // its own context
  for (const Camera& camera : obs.cameras) {
    const RenderOutput first = a.Render(obs.frame, camera, all);
    const RenderOutput other_instance = b.Render(obs.frame, camera, all);
    const RenderOutput other_context = c.Render(obs.frame, camera, all);
    const RenderOutput again = a.Render(obs.frame, camera, all);
    for (const RenderOutput* o : {&other_instance, &other_context, &again}) {
      EXPECT_TRUE(o->rgb == first.rgb);
      EXPECT_TRUE(o->depth == first.depth);
      EXPECT_TRUE(o->segmentation == first.segmentation);
    }
  }
  // RenderViews gives the same bytes as one view at a time.
  std::vector<RenderOutput> outs(obs.cameras.size());
  a.RenderViews(obs.frame, obs.cameras, all, outs);
  for (size_t k = 0; k < outs.size(); ++k) {
    const RenderOutput single = a.Render(obs.frame, obs.cameras[k], all);
    EXPECT_TRUE(outs[k].rgb == single.rgb);
    EXPECT_TRUE(outs[k].depth == single.depth);
  }
}

TEST(RendererTest, ReusesOutputBuffersAndClearsUnrequestedFields) {
  const auto scene = MakeSyntheticBenchScene(2);
  Renderer renderer(SharedContext(), scene.model);
  RenderOutput out;
  renderer.Render(scene.stream[0].frame, scene.stream[0].cameras[0], {true, true}, &out);
  const uint8_t* rgb_buffer = out.rgb.data.data();
  renderer.Render(scene.stream[1].frame, scene.stream[1].cameras[0], {}, &out);
  EXPECT_EQ(out.rgb.data.data(), rgb_buffer);
  EXPECT_TRUE(out.depth.empty());
  EXPECT_TRUE(out.segmentation.empty());
  EXPECT_EQ(out.rgb.data.size(), 256u * 256u * 3u);
}

TEST(RendererTest, MsaaSmoothsRgbButKeepsDepthAndSegmentationSingleSampled) {
  const auto scene = MakeSyntheticBenchScene(2);
  RendererOptions msaa;
  msaa.msaa_samples = 4;
  Renderer plain(SharedContext(), scene.model);
  Renderer smooth(SharedContext(), scene.model, msaa);
  const auto& obs = scene.stream[0];
  const RenderRequest all{.depth = true, .segmentation = true};
  const RenderOutput a = plain.Render(obs.frame, obs.cameras[0], all);
  const RenderOutput b = smooth.Render(obs.frame, obs.cameras[0], all);
  EXPECT_TRUE(a.depth == b.depth);
  EXPECT_TRUE(a.segmentation == b.segmentation);
  EXPECT_FALSE(a.rgb == b.rgb);  // edges differ
  size_t differing = 0;
  for (size_t i = 0; i < a.rgb.data.size(); ++i) differing += a.rgb.data[i] != b.rgb.data[i];
  EXPECT_LT(differing, a.rgb.data.size() / 10);  // only edge pixels change
  EXPECT_TRUE(smooth.Render(obs.frame, obs.cameras[0], all).rgb == b.rgb);
}

TEST(RendererTest, MeshShapeRendersLikeTheEquivalentPrimitive) {
  const auto path = std::filesystem::temp_directory_path() / "axisbench_render_cube.obj";
  {
    // Unit cube as six quads, deliberately wound clockwise on two faces: meshes are two-sided.
    std::ofstream f(path);
    f << "v -0.5 -0.5 -0.5\nv 0.5 -0.5 -0.5\nv 0.5 0.5 -0.5\nv -0.5 0.5 -0.5\n"
         "v -0.5 -0.5 0.5\nv 0.5 -0.5 0.5\nv 0.5 0.5 0.5\nv -0.5 0.5 0.5\n"
         "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 7 8 4\nf 4 1 5 8\n";
  }
  core::VisualShape mesh = Shape(ShapeKind::kMesh, Vector3d::Zero(), 1);
  mesh.mesh_path = path.string();
  mesh.mesh_scale = Vector3d(0.1, 0.2, 0.15);
  core::VisualModel mesh_model, box_model;
  mesh_model.shapes = {mesh};
  box_model.shapes = {Shape(ShapeKind::kBox, {0.1, 0.2, 0.15}, 1)};
  core::VisualFrame frame;
  frame.X_WS = {core::PoseFromXyzRpy({0.5, 0, 0.1}, {0.2, 0.1, 0.7})};
  Camera camera;
  camera.intrinsics = Intrinsics::FromVerticalFov(45.0, 128, 128);
  camera.X_WC = core::OrbitCamera({0.5, 0, 0.1}, 0.8, 30.0, 30.0);
  const RenderRequest all{.depth = true, .segmentation = true};
  const RenderOutput m = Renderer(SharedContext(), mesh_model).Render(frame, camera, all);
  const RenderOutput b = Renderer(SharedContext(), box_model).Render(frame, camera, all);
  constexpr int kMaxMaskDiffPx = 4;  // pixels on shared edges may go either way
  int diff = 0, count = 0;
  for (size_t i = 0; i < m.segmentation.size(); ++i) {
    diff += m.segmentation[i] != b.segmentation[i];
    count += b.segmentation[i] != 0;
    if (m.segmentation[i] != 0 && b.segmentation[i] != 0) {
      EXPECT_NEAR(m.depth[i], b.depth[i], kDepthTolM);
    }
  }
  EXPECT_GT(count, 500);
  EXPECT_LE(diff, kMaxMaskDiffPx);
  std::filesystem::remove(path);
}

TEST(RendererTest, BadInputsThrow) {
  core::VisualShape mesh = Shape(ShapeKind::kMesh, Vector3d::Zero(), 1);
  mesh.mesh_path = "/nonexistent/axisbench/gripper.stl";
  core::VisualModel model;
  model.shapes = {mesh};
  try {
    Renderer renderer(SharedContext(), model);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/axisbench/gripper.stl"), std::string::npos);
  }
  model.shapes = {Shape(ShapeKind::kSphere, Vector3d::Constant(0.1), 1)};
  Renderer renderer(SharedContext(), model);
  Camera camera;
  camera.intrinsics = Intrinsics::FromVerticalFov(45.0, 32, 32);
  camera.X_WC = core::LookAt({1, 0, 0}, {0, 0, 0});
  EXPECT_THROW(renderer.Render(core::VisualFrame{}, camera), InternalError);  // frame size
  core::VisualFrame frame;
  frame.X_WS = {Translation({0, 0, 0})};
  camera.intrinsics.width = 0;
  EXPECT_THROW(renderer.Render(frame, camera), InputError);
  camera.intrinsics = Intrinsics::FromVerticalFov(45.0, 32, 32);
  camera.intrinsics.fx = -1.0;
  EXPECT_THROW(renderer.Render(frame, camera), InputError);
}

TEST(RendererTest, ZeroAlphaShapesAreNotDrawn) {
  core::VisualModel model;
  model.shapes = {Shape(ShapeKind::kBox, {0.2, 0.2, 0.2}, 3, {1, 1, 1, 0})};
  core::VisualFrame frame;
  frame.X_WS = {Translation({0, 0, 0})};
  Camera camera;
  camera.intrinsics = Intrinsics::FromVerticalFov(45.0, 32, 32);
  camera.X_WC = core::LookAt({1, 0, 0}, {0, 0, 0});
  const RenderOutput out =
      Renderer(SharedContext(), model).Render(frame, camera, {.segmentation = true});
  for (int32_t id : out.segmentation) ASSERT_EQ(id, kBackgroundSegment);
}

}  // namespace
}  // namespace axisbench::render
