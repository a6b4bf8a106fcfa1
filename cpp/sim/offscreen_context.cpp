#include "sim/offscreen_context.h"

#include <GL/osmesa.h>
#include <dlfcn.h>

#include <cstdlib>
#include <stdexcept>
#include <vector>

#ifdef BAXTER_SIM_HAVE_EGL
#include <EGL/egl.h>
#include <EGL/eglext.h>
#endif

namespace baxter::sim {
namespace {

// MuJoCo loads its OpenGL functions by looking up OSMesaGetProcAddress / eglGetProcAddress in the
// process's global symbol scope. A Python extension module and its libraries are loaded with
// RTLD_LOCAL, which hides them; re-opening the library RTLD_GLOBAL makes its symbols visible.
void promote_to_global(const char* const* names) {
  for (const char* const* n = names; *n; ++n) {
    if (dlopen(*n, RTLD_NOW | RTLD_GLOBAL)) return;
  }
}

class OsmesaContext : public OffscreenContext {
 public:
  OsmesaContext() {
    static const char* const libs[] = {"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so", nullptr};
    promote_to_global(libs);
    // llvmpipe's rasterizer threads belong to a process-wide screen that a fork()ed child inherits
    // without its threads, so a child of a process that has rendered would wait for them forever.
    // Rasterizing on the calling thread keeps worlds usable in forked pool workers; measured here it
    // costs nothing at 320x240 (75 fps either way). An explicit LP_NUM_THREADS is respected.
    setenv("LP_NUM_THREADS", "0", 0);
    ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (!ctx_) throw std::runtime_error("OSMesaCreateContextExt failed (is Mesa's libOSMesa installed?)");
    make_current();
  }
  ~OsmesaContext() override { OSMesaDestroyContext(ctx_); }
  void make_current() override {
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, kSide, kSide)) {
      throw std::runtime_error("OSMesaMakeCurrent failed");
    }
  }
  std::string backend() const override { return "osmesa"; }

 private:
  static constexpr int kSide = 16;  // MuJoCo draws into its own FBO; this buffer is never read
  OSMesaContext ctx_ = nullptr;
  std::vector<unsigned char> buffer_ = std::vector<unsigned char>(kSide * kSide * 4);
};

#ifdef BAXTER_SIM_HAVE_EGL
class EglContext : public OffscreenContext {
 public:
  EglContext() {
    static const char* const libs[] = {"libEGL.so.1", "libEGL.so", nullptr};
    promote_to_global(libs);
    display_ = device_display();
    if (display_ == EGL_NO_DISPLAY) display_ = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (display_ == EGL_NO_DISPLAY) throw std::runtime_error("EGL: no display");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display_, &major, &minor)) throw std::runtime_error("EGL: eglInitialize failed");
    const EGLint attribs[] = {EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8,
                              EGL_DEPTH_SIZE, 24, EGL_STENCIL_SIZE, 8, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                              EGL_NONE};
    EGLConfig config;
    EGLint n = 0;
    if (!eglChooseConfig(display_, attribs, &config, 1, &n) || n < 1) {
      throw std::runtime_error("EGL: no RGBA8/depth24 OpenGL config");
    }
    if (!eglBindAPI(EGL_OPENGL_API)) throw std::runtime_error("EGL: eglBindAPI(EGL_OPENGL_API) failed");
    ctx_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, nullptr);
    if (ctx_ == EGL_NO_CONTEXT) throw std::runtime_error("EGL: eglCreateContext failed");
    make_current();
  }
  ~EglContext() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, ctx_);
  }
  void make_current() override {
    // Surfaceless (EGL_KHR_surfaceless_context): MuJoCo renders into its own framebuffer object.
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx_)) {
      throw std::runtime_error("EGL: eglMakeCurrent (surfaceless) failed");
    }
  }
  std::string backend() const override { return "egl"; }

 private:
  static EGLDisplay device_display() {
    auto query = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto get_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!query || !get_display) return EGL_NO_DISPLAY;
    EGLDeviceEXT devices[8];
    EGLint n = 0;
    if (!query(8, devices, &n) || n < 1) return EGL_NO_DISPLAY;
    return get_display(EGL_PLATFORM_DEVICE_EXT, devices[0], nullptr);
  }
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext ctx_ = EGL_NO_CONTEXT;
};
#endif

}  // namespace

bool OffscreenContext::egl_available() {
#ifdef BAXTER_SIM_HAVE_EGL
  return true;
#else
  return false;
#endif
}

std::unique_ptr<OffscreenContext> OffscreenContext::create() {
  const char* env = std::getenv("MUJOCO_GL");
  return create(env && *env ? env : "osmesa");
}

std::unique_ptr<OffscreenContext> OffscreenContext::create(const std::string& backend) {
  if (backend == "osmesa") return std::make_unique<OsmesaContext>();
  if (backend == "egl") {
#ifdef BAXTER_SIM_HAVE_EGL
    return std::make_unique<EglContext>();
#else
    throw std::invalid_argument("MUJOCO_GL=egl, but baxter2048 was built without EGL (libEGL not found)");
#endif
  }
  throw std::invalid_argument("MUJOCO_GL='" + backend + "' is not supported: use 'osmesa' (default) or 'egl'");
}

}  // namespace baxter::sim
