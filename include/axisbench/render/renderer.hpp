#pragma once
// OpenGL renderer of a visual snapshot (core::VisualModel + core::VisualFrame) through a pinhole
// core::Camera: RGB, and on request metric depth and segmentation.
//
// Geometry: the projection is built from K exactly, so a world point that core::Camera
// projects to pixel (u, v) is drawn at column round(u), row round(v) (pixel centres at integer
// coordinates, row 0 at the top). Rasterisation samples pixel centres, so a pixel belongs to a
// shape when its centre's ray hits the shape.
//
// Shading: Lambert with one directional light fixed in the world plus ambient; shape alpha is
// ignored (opaque), except that shapes with alpha 0 are not drawn. Primitives are drawn with
// back faces culled; meshes two-sided (their winding is not trusted).
//
// Determinism: the same model, frame, camera and options give byte-identical output, from one
// renderer or several, on the same driver and machine. MSAA is off by default for that reason
// and for the pixel tests.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "axisbench/core/camera.hpp"
#include "axisbench/core/image.hpp"
#include "axisbench/core/visual.hpp"
#include "axisbench/render/egl_context.hpp"
#include "axisbench/render/mesh.hpp"

namespace axisbench::render {

// Depth value of pixels that show no shape (the background).
inline constexpr float kBackgroundDepth = 0.0f;
// Segmentation value of background pixels (VisualShape::segment_id 0 is the background too).
inline constexpr int32_t kBackgroundSegment = 0;

// Settings fixed for a renderer's lifetime.
struct RendererOptions {
  Eigen::Vector3f background_rgb = Eigen::Vector3f(0.55f, 0.62f, 0.70f);  // in [0, 1]
  // Direction *toward* the light, world frame (normalised internally).
  Eigen::Vector3d light_direction_W = Eigen::Vector3d(0.4, 0.3, 1.0);
  float ambient = 0.35f;  // colour factor on every surface
  float diffuse = 0.65f;  // colour factor times max(0, n . light) on lit surfaces
  int msaa_samples = 0;   // 0 (off) or 2, 4, 8: multisampled RGB; depth and segmentation
                          // then come from a second, single-sampled pass
  double z_near = 0.01;   // clipping planes along the optical axis, metres
  double z_far = 20.0;
  Tessellation tessellation;
};

// What one Render call produces.
struct RenderRequest {
  bool depth = false;
  bool segmentation = false;
};

struct RenderOutput {
  core::Image rgb;  // H x W x 3, row 0 at the top
  // H x W, row-major, row 0 at the top: camera-frame z of the visible surface (metres along
  // the optical axis, not along the ray), kBackgroundDepth where nothing is drawn. Empty
  // unless requested.
  std::vector<float> depth;
  // H x W, row-major: segment_id of the visible shape, kBackgroundSegment where nothing is
  // drawn. Empty unless requested.
  std::vector<int32_t> segmentation;
};

class Renderer {
 public:
  // Tessellates and uploads every shape of `model` (meshes loaded once, shared between shapes
  // with the same file and scale). `context` may be shared with other renderers; it is made
  // current on each call. Throws InputError for a bad shape or mesh file (naming it), Error if
  // an OpenGL step fails.
  Renderer(std::shared_ptr<EglContext> context, const core::VisualModel& model,
           const RendererOptions& options = {});
  // As above, with a new context of its own.
  explicit Renderer(const core::VisualModel& model, const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders `frame` (one pose per model shape) through `camera` at its intrinsics' size into
  // `out`, reusing out's buffers (no allocation once they have the size). Fields not in
  // `request` are cleared. Throws InternalError if the frame's size differs from the model's,
  // InputError for invalid intrinsics (non-positive size or focal length, larger than the GL
  // limit).
  void Render(const core::VisualFrame& frame, const core::Camera& camera,
              const RenderRequest& request, RenderOutput* out);
  RenderOutput Render(const core::VisualFrame& frame, const core::Camera& camera,
                      const RenderRequest& request = {});

  // Renders several views of one frame: all views are drawn before any is read back, which
  // lets the driver overlap them. `outs` must hold cameras.size() outputs.
  void RenderViews(const core::VisualFrame& frame, std::span<const core::Camera> cameras,
                   const RenderRequest& request, std::span<RenderOutput> outs);

  const EglContext& context() const { return *context_; }
  size_t num_triangles() const;  // total of the model, for benchmarks

 private:
  struct Gl;
  std::shared_ptr<EglContext> context_;
  std::unique_ptr<Gl> gl_;
};

// The 4x4 matrix taking OpenCV camera-frame points (x right, y down, z forward; homogeneous)
// to OpenGL clip coordinates for a framebuffer whose memory row 0 is image row 0 (so no flip
// is needed on read-back): x_ndc = (2u + 1) / W - 1, y_ndc = (2v + 1) / H - 1, and z_ndc from
// -1 at z_near to +1 at z_far, for the pixel (u, v) of the pinhole model. Exposed for tests.
Eigen::Matrix4d ClipFromCamera(const core::Intrinsics& intrinsics, double z_near, double z_far);

}  // namespace axisbench::render
