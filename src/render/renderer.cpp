#include "axisbench/render/renderer.hpp"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <tuple>

#include "axisbench/core/error.hpp"

namespace axisbench::render {
namespace {

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_clip_from_local;
uniform mat4 u_camera_from_local;  // rigid: OpenCV camera frame from the shape's frame
out vec3 v_position_c;
out vec3 v_normal_c;
void main() {
  vec4 p = vec4(a_position, 1.0);
  gl_Position = u_clip_from_local * p;
  v_position_c = (u_camera_from_local * p).xyz;
  v_normal_c = mat3(u_camera_from_local) * a_normal;
}
)";

// Camera-frame z is affine on a triangle, so its perspective-correct interpolation is exact:
// o_depth is the metric depth without unprojecting the depth buffer.
constexpr const char* kFragmentShader = R"(#version 330 core
in vec3 v_position_c;
in vec3 v_normal_c;
uniform vec3 u_color;
uniform int u_segment;
uniform bool u_two_sided;
uniform vec3 u_light_c;
uniform float u_ambient;
uniform float u_diffuse;
layout(location = 0) out vec4 o_color;
layout(location = 1) out float o_depth;
layout(location = 2) out int o_segment;
void main() {
  vec3 n = normalize(v_normal_c);
  if (u_two_sided && dot(n, v_position_c) > 0.0) n = -n;  // face the camera
  float lambert = max(dot(n, u_light_c), 0.0);
  o_color = vec4(u_color * (u_ambient + u_diffuse * lambert), 1.0);
  o_depth = v_position_c.z;
  o_segment = u_segment;
}
)";

constexpr GLenum kColor = GL_COLOR_ATTACHMENT0;
constexpr GLenum kDepthValue = GL_COLOR_ATTACHMENT1;
constexpr GLenum kSegment = GL_COLOR_ATTACHMENT2;

void CheckGl(const char* step) {
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) {
    std::ostringstream s;
    s << "OpenGL error 0x" << std::hex << err << " in " << step;
    throw Error(s.str());
  }
}

GLuint Compile(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {};
    glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
    glDeleteShader(shader);
    throw Error(std::string("OpenGL shader compilation failed: ") + log);
  }
  return shader;
}

Eigen::Matrix4f ToFloat(const Eigen::Matrix4d& m) { return m.cast<float>(); }

}  // namespace

Eigen::Matrix4d ClipFromCamera(const core::Intrinsics& in, double z_near, double z_far) {
  const double w = in.width, h = in.height;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  // x_ndc = 2 (u + 0.5) / W - 1 with u = fx x / z + cx; likewise y_ndc with v, so window row
  // r holds image row r (memory row 0 = image row 0 = top).
  P(0, 0) = 2.0 * in.fx / w;
  P(0, 2) = (2.0 * in.cx + 1.0) / w - 1.0;
  P(1, 1) = 2.0 * in.fy / h;
  P(1, 2) = (2.0 * in.cy + 1.0) / h - 1.0;
  P(2, 2) = (z_far + z_near) / (z_far - z_near);
  P(2, 3) = -2.0 * z_far * z_near / (z_far - z_near);
  P(3, 2) = 1.0;
  return P;
}

struct Renderer::Gl {
  RendererOptions options;
  GLuint program = 0, vao = 0, vbo = 0, ebo = 0;
  GLint u_clip_from_local = -1, u_camera_from_local = -1, u_color = -1, u_segment = -1,
        u_two_sided = -1, u_light_c = -1, u_ambient = -1, u_diffuse = -1;
  GLint max_size = 0, max_samples = 0;
  size_t triangles = 0;

  struct DrawItem {
    GLsizei count = 0;
    size_t first_index = 0;
    GLint base_vertex = 0;
    bool two_sided = false;  // meshes: no culling, normals flipped toward the camera
    bool visible = true;
    Eigen::Vector3f color = Eigen::Vector3f::Zero();
    int32_t segment = 0;
  };
  std::vector<DrawItem> draws;  // one per model shape

  // Framebuffers of one size, for one view slot of RenderViews.
  struct Target {
    int width = 0, height = 0, slot = 0;
    GLuint fbo = 0, color = 0, depth_value = 0, segment = 0, depth = 0;
    GLuint msaa_fbo = 0, msaa_color = 0, msaa_depth = 0;
  };
  std::vector<Target> targets;

  // Needs the context current.
  void DeleteObjects() {
    for (Target& t : targets) {
      glDeleteFramebuffers(1, &t.fbo);
      glDeleteFramebuffers(1, &t.msaa_fbo);
      const GLuint rbs[] = {t.color, t.depth_value, t.segment, t.depth, t.msaa_color, t.msaa_depth};
      glDeleteRenderbuffers(6, rbs);
    }
    glDeleteBuffers(1, &vbo);
    glDeleteBuffers(1, &ebo);
    glDeleteVertexArrays(1, &vao);
    glDeleteProgram(program);
  }

  void Upload(const core::VisualModel& model) {
    std::vector<float> vertices;  // interleaved position, normal
    std::vector<uint32_t> indices;
    // Meshes with the same file and scale share their vertices.
    std::map<std::tuple<std::string, double, double, double>, DrawItem> mesh_cache;
    for (const core::VisualShape& shape : model.shapes) {
      const auto key = std::make_tuple(shape.mesh_path, shape.mesh_scale.x(), shape.mesh_scale.y(),
                                       shape.mesh_scale.z());
      DrawItem d;
      const auto cached = mesh_cache.find(key);
      if (shape.kind == core::ShapeKind::kMesh && cached != mesh_cache.end()) {
        d = cached->second;
      } else {
        const TriangleMesh mesh = MeshOfShape(shape, options.tessellation);
        d.count = static_cast<GLsizei>(mesh.indices.size());
        d.first_index = indices.size();
        d.base_vertex = static_cast<GLint>(vertices.size() / 6);
        for (size_t i = 0; i < mesh.positions.size(); ++i) {
          vertices.insert(vertices.end(), mesh.positions[i].data(), mesh.positions[i].data() + 3);
          vertices.insert(vertices.end(), mesh.normals[i].data(), mesh.normals[i].data() + 3);
        }
        indices.insert(indices.end(), mesh.indices.begin(), mesh.indices.end());
        if (shape.kind == core::ShapeKind::kMesh) mesh_cache.emplace(key, d);
      }
      d.two_sided = shape.kind == core::ShapeKind::kMesh;
      d.visible = shape.rgba[3] != 0.0f;
      d.color = shape.rgba.head<3>().cwiseMax(0.0f).cwiseMin(1.0f);
      d.segment = shape.segment_id;
      if (d.visible) triangles += static_cast<size_t>(d.count) / 3;
      draws.push_back(d);
    }

    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
                 vertices.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &ebo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(indices.size() * sizeof(uint32_t)), indices.data(),
                 GL_STATIC_DRAW);
    constexpr GLsizei kStride = 6 * sizeof(float);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, kStride, nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, kStride,
                          reinterpret_cast<const void*>(3 * sizeof(float)));
    CheckGl("uploading the model's vertices");
  }

  void BuildProgram() {
    const GLuint vs = Compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = Compile(GL_FRAGMENT_SHADER, kFragmentShader);
    program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = GL_FALSE;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE) {
      char log[2048] = {};
      glGetProgramInfoLog(program, sizeof(log), nullptr, log);
      throw Error(std::string("OpenGL program link failed: ") + log);
    }
    u_clip_from_local = glGetUniformLocation(program, "u_clip_from_local");
    u_camera_from_local = glGetUniformLocation(program, "u_camera_from_local");
    u_color = glGetUniformLocation(program, "u_color");
    u_segment = glGetUniformLocation(program, "u_segment");
    u_two_sided = glGetUniformLocation(program, "u_two_sided");
    u_light_c = glGetUniformLocation(program, "u_light_c");
    u_ambient = glGetUniformLocation(program, "u_ambient");
    u_diffuse = glGetUniformLocation(program, "u_diffuse");
    glUseProgram(program);
    glUniform1f(u_ambient, options.ambient);
    glUniform1f(u_diffuse, options.diffuse);
    CheckGl("building the shader program");
  }

  // Everything this renderer relies on, set on each call since the context may be shared.
  void BindState() const {
    glUseProgram(program);
    glBindVertexArray(vao);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_DITHER);
    glDisable(GL_BLEND);
    // The projection keeps image rows in memory order (v down), which mirrors the screen:
    // faces wound counter-clockwise seen from outside appear clockwise.
    glFrontFace(GL_CW);
    glCullFace(GL_BACK);
  }

  static GLuint Renderbuffer(GLenum format, int w, int h, int samples) {
    GLuint rb = 0;
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    if (samples > 0) {
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, w, h);
    } else {
      glRenderbufferStorage(GL_RENDERBUFFER, format, w, h);
    }
    return rb;
  }

  static void CheckComplete(const char* what) {
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      std::ostringstream s;
      s << "OpenGL " << what << " framebuffer incomplete (status 0x" << std::hex << status << ")";
      throw Error(s.str());
    }
  }

  Target& TargetFor(int w, int h, int slot) {
    for (Target& t : targets) {
      if (t.width == w && t.height == h && t.slot == slot) return t;
    }
    Target t;
    t.width = w;
    t.height = h;
    t.slot = slot;
    glGenFramebuffers(1, &t.fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
    t.color = Renderbuffer(GL_RGBA8, w, h, 0);
    t.depth_value = Renderbuffer(GL_R32F, w, h, 0);
    t.segment = Renderbuffer(GL_R32I, w, h, 0);
    t.depth = Renderbuffer(GL_DEPTH_COMPONENT24, w, h, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, kColor, GL_RENDERBUFFER, t.color);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, kDepthValue, GL_RENDERBUFFER, t.depth_value);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, kSegment, GL_RENDERBUFFER, t.segment);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth);
    CheckComplete("render");
    if (options.msaa_samples > 0) {
      const int samples = std::min(options.msaa_samples, static_cast<int>(max_samples));
      glGenFramebuffers(1, &t.msaa_fbo);
      glBindFramebuffer(GL_FRAMEBUFFER, t.msaa_fbo);
      t.msaa_color = Renderbuffer(GL_RGBA8, w, h, samples);
      t.msaa_depth = Renderbuffer(GL_DEPTH_COMPONENT24, w, h, samples);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, kColor, GL_RENDERBUFFER, t.msaa_color);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.msaa_depth);
      CheckComplete("multisampled render");
    }
    CheckGl("creating a framebuffer");
    targets.push_back(t);
    return targets.back();
  }

  void DrawShapes(const core::VisualFrame& frame, const core::Camera& camera) {
    const core::Intrinsics& in = camera.intrinsics;
    glViewport(0, 0, in.width, in.height);
    const Eigen::Matrix4d T_cw = camera.T_cw();
    const Eigen::Matrix4d P = ClipFromCamera(in, options.z_near, options.z_far);
    const Eigen::Matrix4d PT = P * T_cw;
    const Eigen::Vector3f light_c =
        (T_cw.topLeftCorner<3, 3>() * options.light_direction_W.normalized()).cast<float>();
    glUniform3fv(u_light_c, 1, light_c.data());
    bool culling = true;
    glEnable(GL_CULL_FACE);
    for (size_t i = 0; i < draws.size(); ++i) {
      const DrawItem& d = draws[i];
      if (!d.visible || d.count == 0) continue;
      const Eigen::Matrix4d& X_WS = frame.X_WS[i].matrix();
      const Eigen::Matrix4f clip_from_local = ToFloat(PT * X_WS);
      const Eigen::Matrix4f camera_from_local = ToFloat(T_cw * X_WS);
      glUniformMatrix4fv(u_clip_from_local, 1, GL_FALSE, clip_from_local.data());
      glUniformMatrix4fv(u_camera_from_local, 1, GL_FALSE, camera_from_local.data());
      glUniform3fv(u_color, 1, d.color.data());
      glUniform1i(u_segment, d.segment);
      glUniform1i(u_two_sided, d.two_sided ? 1 : 0);
      if (culling == d.two_sided) {
        culling = !d.two_sided;
        if (culling) {
          glEnable(GL_CULL_FACE);
        } else {
          glDisable(GL_CULL_FACE);
        }
      }
      glDrawElementsBaseVertex(GL_TRIANGLES, d.count, GL_UNSIGNED_INT,
                               reinterpret_cast<const void*>(d.first_index * sizeof(uint32_t)),
                               d.base_vertex);
    }
  }

  // Draws one view into its target; the result stays on the GPU until ReadBack.
  void DrawView(const core::VisualFrame& frame, const core::Camera& camera,
                const RenderRequest& request, int slot) {
    const core::Intrinsics& in = camera.intrinsics;
    const Target& t = TargetFor(in.width, in.height, slot);
    const GLfloat background[4] = {options.background_rgb.x(), options.background_rgb.y(),
                                   options.background_rgb.z(), 1.0f};
    const GLfloat background_depth[4] = {kBackgroundDepth, 0, 0, 0};
    const GLint background_segment[4] = {kBackgroundSegment, 0, 0, 0};
    const GLfloat far_depth = 1.0f;
    const bool aux = request.depth || request.segmentation;
    const GLenum depth_buffer = request.depth ? kDepthValue : GL_NONE;
    const GLenum segment_buffer = request.segmentation ? kSegment : GL_NONE;

    if (t.msaa_fbo != 0) {
      glBindFramebuffer(GL_FRAMEBUFFER, t.msaa_fbo);
      glDrawBuffers(1, &kColor);
      glClearBufferfv(GL_COLOR, 0, background);
      glClearBufferfv(GL_DEPTH, 0, &far_depth);
      DrawShapes(frame, camera);
      glBindFramebuffer(GL_READ_FRAMEBUFFER, t.msaa_fbo);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, t.fbo);
      glReadBuffer(kColor);
      glDrawBuffers(1, &kColor);
      glBlitFramebuffer(0, 0, in.width, in.height, 0, 0, in.width, in.height, GL_COLOR_BUFFER_BIT,
                        GL_NEAREST);
      if (aux) {  // depth and ids single-sampled: resolving them would mix surfaces
        glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
        const GLenum buffers[3] = {GL_NONE, depth_buffer, segment_buffer};
        glDrawBuffers(3, buffers);
        glClearBufferfv(GL_COLOR, 1, background_depth);
        glClearBufferiv(GL_COLOR, 2, background_segment);
        glClearBufferfv(GL_DEPTH, 0, &far_depth);
        DrawShapes(frame, camera);
      }
    } else {
      glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
      const GLenum buffers[3] = {kColor, depth_buffer, segment_buffer};
      glDrawBuffers(aux ? 3 : 1, buffers);
      glClearBufferfv(GL_COLOR, 0, background);
      if (request.depth) glClearBufferfv(GL_COLOR, 1, background_depth);
      if (request.segmentation) glClearBufferiv(GL_COLOR, 2, background_segment);
      glClearBufferfv(GL_DEPTH, 0, &far_depth);
      DrawShapes(frame, camera);
    }
  }

  void ReadBack(const core::Camera& camera, const RenderRequest& request, int slot,
                RenderOutput* out) {
    const int w = camera.intrinsics.width, h = camera.intrinsics.height;
    const Target& t = TargetFor(w, h, slot);
    const size_t n = static_cast<size_t>(w) * h;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, t.fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    out->rgb.Resize(w, h);
    glReadBuffer(kColor);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, out->rgb.data.data());
    if (request.depth) {
      out->depth.resize(n);
      glReadBuffer(kDepthValue);
      glReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, out->depth.data());
    } else {
      out->depth.clear();
    }
    if (request.segmentation) {
      out->segmentation.resize(n);
      glReadBuffer(kSegment);
      glReadPixels(0, 0, w, h, GL_RED_INTEGER, GL_INT, out->segmentation.data());
    } else {
      out->segmentation.clear();
    }
    CheckGl("reading back a rendered view");
  }

  void Validate(const core::VisualFrame& frame, const core::Camera& camera) const {
    AXB_CHECK(frame.X_WS.size() == draws.size(),
              "visual frame has " + std::to_string(frame.X_WS.size()) + " poses for a model of " +
                  std::to_string(draws.size()) + " shapes");
    const core::Intrinsics& in = camera.intrinsics;
    if (in.width <= 0 || in.height <= 0 || in.width > max_size || in.height > max_size ||
        !(in.fx > 0.0 && in.fy > 0.0 && std::isfinite(in.fx) && std::isfinite(in.fy) &&
          std::isfinite(in.cx) && std::isfinite(in.cy))) {
      std::ostringstream s;
      s << "camera intrinsics: need 0 < width, height <= " << max_size
        << " and positive finite focal lengths, got " << in.width << "x" << in.height << ", fx "
        << in.fx << ", fy " << in.fy;
      throw InputError(s.str());
    }
  }
};

Renderer::Renderer(std::shared_ptr<EglContext> context, const core::VisualModel& model,
                   const RendererOptions& options)
    : context_(std::move(context)), gl_(std::make_unique<Gl>()) {
  AXB_CHECK(context_ != nullptr, "Renderer needs an EGL context");
  if (!(options.z_near > 0.0 && options.z_far > options.z_near)) {
    throw InputError("renderer options: need 0 < z_near < z_far");
  }
  if (options.msaa_samples < 0) throw InputError("renderer options: msaa_samples must be >= 0");
  context_->MakeCurrent();
  gl_->options = options;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &gl_->max_size);
  glGetIntegerv(GL_MAX_SAMPLES, &gl_->max_samples);
  gl_->Upload(model);  // loads every mesh before creating any GL object, so bad input leaks none
  gl_->BuildProgram();
}

Renderer::Renderer(const core::VisualModel& model, const RendererOptions& options)
    : Renderer(std::make_shared<EglContext>(), model, options) {}

Renderer::~Renderer() {
  // Without the context current the GL objects cannot be deleted here; they go with it.
  if (context_->TryMakeCurrent()) gl_->DeleteObjects();
}

void Renderer::Render(const core::VisualFrame& frame, const core::Camera& camera,
                      const RenderRequest& request, RenderOutput* out) {
  RenderViews(frame, std::span<const core::Camera>(&camera, 1), request,
              std::span<RenderOutput>(out, 1));
}

RenderOutput Renderer::Render(const core::VisualFrame& frame, const core::Camera& camera,
                              const RenderRequest& request) {
  RenderOutput out;
  Render(frame, camera, request, &out);
  return out;
}

void Renderer::RenderViews(const core::VisualFrame& frame, std::span<const core::Camera> cameras,
                           const RenderRequest& request, std::span<RenderOutput> outs) {
  AXB_CHECK(outs.size() == cameras.size(), "RenderViews needs one output per camera");
  for (const core::Camera& camera : cameras) gl_->Validate(frame, camera);
  // Several renderers may share a context, each with its own program and VAO: bind ours.
  context_->MakeCurrent();
  gl_->BindState();
  for (size_t i = 0; i < cameras.size(); ++i) {
    gl_->DrawView(frame, cameras[i], request, static_cast<int>(i));
  }
  for (size_t i = 0; i < cameras.size(); ++i) {
    gl_->ReadBack(cameras[i], request, static_cast<int>(i), &outs[i]);
  }
}

size_t Renderer::num_triangles() const { return gl_->triangles; }

}  // namespace axisbench::render
