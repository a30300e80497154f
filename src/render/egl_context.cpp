#include "axisbench/render/egl_context.hpp"

#include <dlfcn.h>
#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "axisbench/core/error.hpp"
#include "axisbench/core/host.hpp"

namespace axisbench::render {
namespace {

constexpr int kGlMajor = 3;
constexpr int kGlMinor = 3;

bool HasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == '\0' || p[n] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

// libepoxy aborts the process when it cannot dlopen libEGL or a GL library; check first so
// that a missing package becomes an Error with a message instead.
void RequireLibrary(const char* const* names, const char* what) {
  for (const char* const* n = names; *n != nullptr; ++n) {
    if (void* h = dlopen(*n, RTLD_LAZY | RTLD_LOCAL)) {
      dlclose(h);
      return;
    }
  }
  throw Error(EglFailureMessage("dlopen", 0, std::string("cannot load ") + what));
}

struct Attempt {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string label;
};

}  // namespace

std::string EglErrorName(int32_t egl_error) {
  switch (egl_error) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    default:
      return "unknown EGL error";
  }
}

std::string EglFailureMessage(std::string_view call, int32_t egl_error, std::string_view detail) {
  char code[16];
  std::snprintf(code, sizeof(code), "0x%04X", static_cast<unsigned>(egl_error));
  std::string msg = "headless rendering: " + std::string(call) + " failed";
  if (egl_error != 0) msg += std::string(" (") + EglErrorName(egl_error) + ", " + code + ")";
  if (!detail.empty()) msg += ": " + std::string(detail);
  msg +=
      ". Headless EGL needs, on CPU-only machines, Mesa (Debian packages libegl1 libopengl0 "
      "libegl-mesa0 libgl1-mesa-dri); on NVIDIA GPUs, the NVIDIA driver's EGL library "
      "libEGL_nvidia.so.0 and its glvnd vendor file (10_nvidia.json under "
      "/usr/share/glvnd/egl_vendor.d or __EGL_VENDOR_LIBRARY_FILENAMES)";
  return msg;
}

struct EglContext::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  EGLSurface surface = EGL_NO_SURFACE;  // 1x1 pbuffer when surfaceless is unsupported
  std::string description;
  bool software = false;

  ~Impl() {
    if (display == EGL_NO_DISPLAY) return;
    if (eglGetCurrentContext() == context) {
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    if (surface != EGL_NO_SURFACE) eglDestroySurface(display, surface);
    if (context != EGL_NO_CONTEXT) eglDestroyContext(display, context);
    // No eglTerminate: displays are per process and shared by every context made on them
    // (EGL returns the same handle for the same device), so terminating would break others.
  }

  // Initialises `display` and creates a current GL 3.3 core context on it. Returns an empty
  // string on success, otherwise the failure (the call and its EGL error).
  std::string TryDisplay(EGLDisplay d) {
    auto fail = [](const char* call) {
      const EGLint err = eglGetError();
      return std::string(call) + " failed (" + EglErrorName(err) + ")";
    };
    EGLint major = 0, minor = 0;
    if (d == EGL_NO_DISPLAY) return "eglGetPlatformDisplayEXT returned no display";
    if (!eglInitialize(d, &major, &minor)) return fail("eglInitialize");
    if (!eglBindAPI(EGL_OPENGL_API)) return fail("eglBindAPI(EGL_OPENGL_API)");
    const char* exts = eglQueryString(d, EGL_EXTENSIONS);
    const bool surfaceless = HasExtension(exts, "EGL_KHR_surfaceless_context");

    const EGLint config_attribs[] = {EGL_SURFACE_TYPE,
                                     EGL_PBUFFER_BIT,
                                     EGL_RENDERABLE_TYPE,
                                     EGL_OPENGL_BIT,
                                     EGL_RED_SIZE,
                                     8,
                                     EGL_GREEN_SIZE,
                                     8,
                                     EGL_BLUE_SIZE,
                                     8,
                                     EGL_NONE};
    EGLConfig config = nullptr;
    EGLint num_configs = 0;
    if (!eglChooseConfig(d, config_attribs, &config, 1, &num_configs)) {
      return fail("eglChooseConfig");
    }
    if (num_configs == 0) return "eglChooseConfig found no OpenGL pbuffer config";

    const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION_KHR,
                                      kGlMajor,
                                      EGL_CONTEXT_MINOR_VERSION_KHR,
                                      kGlMinor,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK_KHR,
                                      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT_KHR,
                                      EGL_NONE};
    EGLContext ctx = eglCreateContext(d, config, EGL_NO_CONTEXT, context_attribs);
    if (ctx == EGL_NO_CONTEXT) return fail("eglCreateContext(OpenGL 3.3 core)");
    EGLSurface surf = EGL_NO_SURFACE;
    if (!surfaceless) {
      const EGLint pbuffer_attribs[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
      surf = eglCreatePbufferSurface(d, config, pbuffer_attribs);
      if (surf == EGL_NO_SURFACE) {
        const std::string why = fail("eglCreatePbufferSurface");
        eglDestroyContext(d, ctx);
        return why;
      }
    }
    if (!eglMakeCurrent(d, surf, surf, ctx)) {
      const std::string why = fail("eglMakeCurrent");
      if (surf != EGL_NO_SURFACE) eglDestroySurface(d, surf);
      eglDestroyContext(d, ctx);
      return why;
    }
    if (epoxy_gl_version() < kGlMajor * 10 + kGlMinor) {
      eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (surf != EGL_NO_SURFACE) eglDestroySurface(d, surf);
      eglDestroyContext(d, ctx);
      return "the context's OpenGL version is below 3.3";
    }
    display = d;
    context = ctx;
    surface = surf;
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    const std::string r = renderer ? renderer : "?";
    software = r.find("llvmpipe") != std::string::npos || r.find("softpipe") != std::string::npos ||
               r.find("swrast") != std::string::npos;
    description = "EGL " + std::to_string(major) + "." + std::to_string(minor) + ", GL " +
                  (version ? version : "?") + ", renderer " + r;
    return "";
  }
};

std::string PinRasterizerCodeGeneration() {
  static const std::string setting = [] {
    if (core::NativeCpuRequested()) {
      const char* v = std::getenv("LP_NATIVE_VECTOR_WIDTH");
      return std::string("native") + (v ? std::string(" (LP_NATIVE_VECTOR_WIDTH=") + v + ")" : "");
    }
    setenv("LP_NATIVE_VECTOR_WIDTH", "256", /*overwrite=*/1);
    return std::string("256 bits (pinned)");
  }();
  return setting;
}

EglContext::EglContext(const EglContextOptions& options) : impl_(std::make_unique<Impl>()) {
  PinRasterizerCodeGeneration();
  static const char* const kEglLibs[] = {"libEGL.so.1", nullptr};
  static const char* const kGlLibs[] = {"libOpenGL.so.0", "libGL.so.1", nullptr};
  RequireLibrary(kEglLibs, "libEGL.so.1 (Debian package libegl1)");
  RequireLibrary(kGlLibs, "libOpenGL.so.0 or libGL.so.1 (Debian packages libopengl0, libgl1)");

  const char* client_exts = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!HasExtension(client_exts, "EGL_EXT_platform_base")) {
    throw Error(EglFailureMessage("eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS)", eglGetError(),
                                  "the EGL client library lacks EGL_EXT_platform_base"));
  }

  // Candidate displays, best first: hardware devices, the software device, Mesa surfaceless.
  std::vector<Attempt> hardware, software;
  if (HasExtension(client_exts, "EGL_EXT_platform_device") &&
      (HasExtension(client_exts, "EGL_EXT_device_enumeration") ||
       HasExtension(client_exts, "EGL_EXT_device_base"))) {
    EGLint n = 0;
    if (eglQueryDevicesEXT(0, nullptr, &n) && n > 0) {
      std::vector<EGLDeviceEXT> devices(static_cast<size_t>(n));
      eglQueryDevicesEXT(n, devices.data(), &n);
      int hardware_index = 0;
      for (EGLint i = 0; i < n; ++i) {
        const char* dev_exts = eglQueryDeviceStringEXT(devices[i], EGL_EXTENSIONS);
        const bool is_sw = HasExtension(dev_exts, "EGL_MESA_device_software");
        Attempt a;
        a.label = "EGL device " + std::to_string(i) + (is_sw ? " (software)" : " (hardware)");
        if (is_sw) {
          a.display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
          software.push_back(a);
        } else {
          const bool wanted = options.device_index < 0 || options.device_index == hardware_index;
          ++hardware_index;
          if (!wanted || options.preference == EglDevicePreference::kSoftwareOnly) continue;
          a.display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
          hardware.push_back(a);
        }
      }
    }
  }
  std::vector<Attempt> attempts = hardware;
  attempts.insert(attempts.end(), software.begin(), software.end());
  if (HasExtension(client_exts, "EGL_MESA_platform_surfaceless")) {
    Attempt a;
    a.label = "Mesa surfaceless platform";
    a.display =
        eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    attempts.push_back(a);
  }

  std::string tried;
  for (const Attempt& a : attempts) {
    const std::string why = impl_->TryDisplay(a.display);
    if (why.empty()) {
      if (options.preference == EglDevicePreference::kSoftwareOnly && !impl_->software) {
        tried += (tried.empty() ? "" : "; ") + a.label + ": not a software renderer";
        impl_ = std::make_unique<Impl>();
        continue;
      }
      impl_->description = a.label + ", " + impl_->description;
      return;
    }
    tried += (tried.empty() ? "" : "; ") + a.label + ": " + why;
  }
  if (attempts.empty()) {
    throw Error(EglFailureMessage("eglGetPlatformDisplayEXT", 0,
                                  "the EGL library offers neither EGL_EXT_platform_device nor "
                                  "EGL_MESA_platform_surfaceless (client extensions: " +
                                      std::string(client_exts ? client_exts : "none") + ")"));
  }
  throw Error(EglFailureMessage("creating an OpenGL 3.3 core context", 0, "tried " + tried));
}

EglContext::~EglContext() = default;

void EglContext::MakeCurrent() {
  if (eglGetCurrentContext() == impl_->context) return;
  if (!eglMakeCurrent(impl_->display, impl_->surface, impl_->surface, impl_->context)) {
    const EGLint err = eglGetError();
    throw Error(EglFailureMessage("eglMakeCurrent", err, impl_->description));
  }
}

bool EglContext::TryMakeCurrent() noexcept {
  return eglGetCurrentContext() == impl_->context ||
         eglMakeCurrent(impl_->display, impl_->surface, impl_->surface, impl_->context);
}

const std::string& EglContext::description() const { return impl_->description; }

bool EglContext::is_software() const { return impl_->software; }

}  // namespace axisbench::render
