#pragma once
// A headless OpenGL 3.3 core context through EGL: no window system, no display server.
//
// Display selection: first EGL_EXT_platform_device (a GPU's EGL device, e.g. NVIDIA's, is
// preferred to Mesa's software device), then EGL_MESA_platform_surfaceless (Mesa llvmpipe on
// CPU-only machines). The context is made current without a surface (EGL_KHR_surfaceless_
// context) where the driver allows it, else with a 1x1 pbuffer; drawing goes to framebuffer
// objects owned by the renderer.
//
// Threading: a context is current on at most one thread at a time. Use an EglContext and the
// renderers drawing with it from one thread (one context per worker).

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace axisbench::render {

enum class EglDevicePreference {
  kAuto,          // a hardware EGL device if one initialises, else software
  kSoftwareOnly,  // Mesa's software rasteriser (llvmpipe), e.g. for bit-exact reference images
};

struct EglContextOptions {
  EglDevicePreference preference = EglDevicePreference::kAuto;
  // Among hardware EGL devices, use the one with this index (in eglQueryDevicesEXT order);
  // -1 takes the first that initialises. Ignored for kSoftwareOnly.
  int device_index = -1;
};

class EglContext {
 public:
  // Creates the display and the context and makes it current on the calling thread.
  // Throws Error naming the EGL call that failed, its EGL error code and the packages that are
  // likely missing (see EglFailureMessage).
  explicit EglContext(const EglContextOptions& options = {});
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Makes this context current on the calling thread (cheap when it already is).
  // Throws Error if eglMakeCurrent fails.
  void MakeCurrent();
  // As MakeCurrent, but reports failure instead of throwing (for destructors).
  bool TryMakeCurrent() noexcept;

  // e.g. "EGL device platform (NVIDIA), GL 3.3.0 NVIDIA 535.x, renderer NVIDIA H100".
  const std::string& description() const;
  // True when drawing runs on Mesa's software rasteriser.
  bool is_software() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Pins Mesa llvmpipe's shader code generation to 256-bit vectors (AVX2: LP_NATIVE_VECTOR_WIDTH
// = 256) unless AXISBENCH_NATIVE_CPU=1 (core/host.hpp). llvmpipe otherwise compiles for what the
// Mesa build thinks best for the CPU it finds (256 bits on this machine's AVX-512 CPU with
// Debian 12's Mesa 22.3, 512 when asked), and vector width is a host-dependent choice a render
// fingerprint must not depend on. EglContext calls it before initialising a display (the
// setting is read once per process, when llvmpipe starts); idempotent. Returns the setting in
// effect, e.g. "256 bits (pinned)" or "native".
std::string PinRasterizerCodeGeneration();

// Name of an EGL error code, e.g. 0x3001 -> "EGL_NOT_INITIALIZED".
std::string EglErrorName(int32_t egl_error);

// The message of a failed EGL step: the call, its error code and name, `detail` (what was
// tried) and the Debian packages that provide headless EGL (libegl1 libegl-mesa0
// libgl1-mesa-dri for Mesa on CPUs; the NVIDIA driver's libEGL_nvidia for GPUs).
std::string EglFailureMessage(std::string_view call, int32_t egl_error, std::string_view detail);

}  // namespace axisbench::render
