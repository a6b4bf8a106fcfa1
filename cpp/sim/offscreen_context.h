// An OpenGL context for offscreen rendering, owned by one World.
//
// OSMesa (software, works on any CPU) is the default; MUJOCO_GL=egl selects EGL (a GPU's driver, or
// Mesa's surfaceless EGL) when the library was built with it. MuJoCo then renders into its own
// framebuffer object (mjFB_OFFSCREEN), so the context's default framebuffer is only a token.
// A context is current on one thread at a time: make_current() before every MuJoCo rendering call.
#pragma once

#include <memory>
#include <string>

namespace baxter::sim {

class OffscreenContext {
 public:
  virtual ~OffscreenContext() = default;
  virtual void make_current() = 0;
  virtual std::string backend() const = 0;  // "osmesa" or "egl"

  // Backend from the environment: MUJOCO_GL unset/"osmesa" -> OSMesa, "egl" -> EGL; anything else
  // is an std::invalid_argument naming the accepted values. Failure to create -> std::runtime_error.
  static std::unique_ptr<OffscreenContext> create();
  static std::unique_ptr<OffscreenContext> create(const std::string& backend);
  static bool egl_available();  // compiled with EGL
};

}  // namespace baxter::sim
