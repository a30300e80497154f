#include "axisbench/render/egl_context.hpp"

#include <gtest/gtest.h>

#include "render/render_fixture.hpp"

namespace axisbench::render {
namespace {

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(EglContextTest, ErrorNamesAreEglNames) {
  EXPECT_EQ(EglErrorName(0x3000), "EGL_SUCCESS");
  EXPECT_EQ(EglErrorName(0x3001), "EGL_NOT_INITIALIZED");
  EXPECT_EQ(EglErrorName(0x3008), "EGL_BAD_DISPLAY");
  EXPECT_EQ(EglErrorName(0x1234), "unknown EGL error");
}

TEST(EglContextTest, FailureMessageNamesCallCodeAndPackages) {
  const std::string msg = EglFailureMessage("eglInitialize", 0x3001, "Mesa surfaceless platform");
  EXPECT_TRUE(Contains(msg, "eglInitialize failed")) << msg;
  EXPECT_TRUE(Contains(msg, "EGL_NOT_INITIALIZED, 0x3001")) << msg;
  EXPECT_TRUE(Contains(msg, "Mesa surfaceless platform")) << msg;
  EXPECT_TRUE(Contains(msg, "libegl-mesa0")) << msg;
  EXPECT_TRUE(Contains(msg, "libgl1-mesa-dri")) << msg;
  EXPECT_TRUE(Contains(msg, "libEGL_nvidia")) << msg;
  // No error code (a failure before any EGL call): no code in the message.
  EXPECT_FALSE(Contains(EglFailureMessage("dlopen", 0, "cannot load libEGL.so.1"), "0x"));
}

TEST(EglContextTest, CreatesAnOpenGlContext) {
  const auto context = testing::SharedContext();
  EXPECT_TRUE(Contains(context->description(), "GL ")) << context->description();
  EXPECT_NO_THROW(context->MakeCurrent());
  EXPECT_TRUE(context->TryMakeCurrent());
}

TEST(EglContextTest, SoftwareOnlyGivesSoftwareRenderer) {
  EglContext context({.preference = EglDevicePreference::kSoftwareOnly});
  EXPECT_TRUE(context.is_software()) << context.description();
  EXPECT_NO_THROW(testing::SharedContext()->MakeCurrent());  // switching back works
}

}  // namespace
}  // namespace axisbench::render
