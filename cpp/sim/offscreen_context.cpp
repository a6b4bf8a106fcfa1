#include "sim/offscreen_context.h"

#include <GL/osmesa.h>
#include <dlfcn.h>

#include <cstdlib>
#include <string>
#include <stdexcept>
#include <vector>

#if __has_include(<EGL/egl.h>) && __has_include(<EGL/eglext.h>)
#define BAXTER_SIM_HAVE_EGL 1
#define EGL_EGL_PROTOTYPES 0  // function pointers only: libEGL is opened at run time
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
// libEGL is opened at run time, not linked: MuJoCo picks its GL loader by which of eglGetProcAddress /
// OSMesaGetProcAddress it finds in the global scope, so a linked libEGL would hijack the OSMesa path.
class EglContext : public OffscreenContext {
 public:
  EglContext() {
    lib_ = dlopen("libEGL.so.1", RTLD_NOW | RTLD_GLOBAL);
    if (!lib_) throw std::runtime_error(std::string("EGL: cannot open libEGL.so.1: ") + dlerror());
    load(get_proc_, "eglGetProcAddress");
    load(get_display_, "eglGetDisplay");
    load(initialize_, "eglInitialize");
    load(choose_config_, "eglChooseConfig");
    load(bind_api_, "eglBindAPI");
    load(create_context_, "eglCreateContext");
    load(make_current_, "eglMakeCurrent");
    load(destroy_context_, "eglDestroyContext");
    display_ = device_display();
    if (display_ == EGL_NO_DISPLAY) display_ = get_display_(EGL_DEFAULT_DISPLAY);
    if (display_ == EGL_NO_DISPLAY) throw std::runtime_error("EGL: no display");
    EGLint major = 0, minor = 0;
    if (!initialize_(display_, &major, &minor)) throw std::runtime_error("EGL: eglInitialize failed");
    // EGL_SURFACE_TYPE defaults to EGL_WINDOW_BIT, which a headless display has none of.
    const EGLint attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                              EGL_BLUE_SIZE, 8, EGL_DEPTH_SIZE, 24, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                              EGL_NONE};
    EGLConfig config;
    EGLint n = 0;
    if (!choose_config_(display_, attribs, &config, 1, &n) || n < 1) {
      throw std::runtime_error("EGL: no RGB8/depth24 desktop-OpenGL pbuffer config");
    }
    if (!bind_api_(EGL_OPENGL_API)) throw std::runtime_error("EGL: eglBindAPI(EGL_OPENGL_API) failed");
    ctx_ = create_context_(display_, config, EGL_NO_CONTEXT, nullptr);
    if (ctx_ == EGL_NO_CONTEXT) throw std::runtime_error("EGL: eglCreateContext failed");
    make_current();
  }
  ~EglContext() override {
    make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    destroy_context_(display_, ctx_);
  }
  void make_current() override {
    // Surfaceless (EGL_KHR_surfaceless_context): MuJoCo renders into its own framebuffer object.
    if (!make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx_)) {
      throw std::runtime_error("EGL: eglMakeCurrent (surfaceless) failed");
    }
  }
  std::string backend() const override { return "egl"; }

 private:
  template <class F>
  void load(F& f, const char* name) {
    f = reinterpret_cast<F>(dlsym(lib_, name));
    if (!f) throw std::runtime_error(std::string("EGL: libEGL has no ") + name);
  }
  EGLDisplay device_display() {
    auto query = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(get_proc_("eglQueryDevicesEXT"));
    auto platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(get_proc_("eglGetPlatformDisplayEXT"));
    if (!query || !platform_display) return EGL_NO_DISPLAY;
    EGLDeviceEXT devices[8];
    EGLint n = 0;
    if (!query(8, devices, &n) || n < 1) return EGL_NO_DISPLAY;
    return platform_display(EGL_PLATFORM_DEVICE_EXT, devices[0], nullptr);
  }
  void* lib_ = nullptr;
  PFNEGLGETPROCADDRESSPROC get_proc_ = nullptr;
  PFNEGLGETDISPLAYPROC get_display_ = nullptr;
  PFNEGLINITIALIZEPROC initialize_ = nullptr;
  PFNEGLCHOOSECONFIGPROC choose_config_ = nullptr;
  PFNEGLBINDAPIPROC bind_api_ = nullptr;
  PFNEGLCREATECONTEXTPROC create_context_ = nullptr;
  PFNEGLMAKECURRENTPROC make_current_ = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_context_ = nullptr;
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
