// A toy touchscreen scene for the touchscreen's tests: a 200 x 100 px glass (20 x 10 mm) and a ball
// (r = 5 mm) on x/y/z slide joints with position servos, pressed onto it.
#pragma once

#include <mujoco/mujoco.h>

#include <cstring>
#include <memory>
#include <stdexcept>

#include "sim/mujoco_errors.h"
#include "sim/touchscreen.h"

namespace baxter::sim {

inline const char* kPenScene = R"(
<mujoco>
  <option timestep="0.002" gravity="0 0 0"/>
  <worldbody>
    <geom name="screen" type="box" size="0.01 0.005 0.001" pos="0 0 -0.001" contype="0" conaffinity="0"/>
    <body name="pen" pos="0 0 0.005">
      <joint name="x" type="slide" axis="1 0 0" damping="5"/>
      <joint name="y" type="slide" axis="0 1 0" damping="5"/>
      <joint name="z" type="slide" axis="0 0 1" damping="5"/>
      <geom name="tip" type="sphere" size="0.005" mass="0.1" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <contact><pair geom1="tip" geom2="screen" solref="-2000 -40" solimp="0.1 0.1 0.001"/></contact>
  <actuator>
    <position joint="x" kp="500"/><position joint="y" kp="500"/><position joint="z" kp="1000"/>
  </actuator>
</mujoco>)";

struct Pen {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::unique_ptr<Touchscreen> screen;
  Pen() {
    install_mujoco_handlers();
    mjVFS vfs;
    mj_defaultVFS(&vfs);
    mj_makeEmptyFileVFS(&vfs, "pen.xml", int(std::strlen(kPenScene)));
    std::memcpy(vfs.filedata[0], kPenScene, std::strlen(kPenScene));
    char err[500] = "";
    m = mj_loadXML("pen.xml", &vfs, err, sizeof(err));
    mj_deleteVFS(&vfs);
    if (!m) throw std::runtime_error(err);
    d = mj_makeData(m);
    screen = std::make_unique<Touchscreen>(m, "tip", "screen", 200, 100);
    TouchscreenConfig c;
    c.pixels_per_css_pixel = 1.0;
    screen->set_config(c);
    mj_forward(m, d);
  }
  ~Pen() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  // Servo the pen to (x, y) mm from the centre with its tip z mm above the glass, for `seconds`.
  void go(double x, double y, double z, double seconds) {
    d->ctrl[0] = x * 1e-3, d->ctrl[1] = y * 1e-3, d->ctrl[2] = z * 1e-3;
    for (int i = 0; i < int(seconds / m->opt.timestep); ++i) {
      double t = d->time;
      mj_step(m, d);
      screen->update(m, d, t);
    }
  }
};

}  // namespace baxter::sim
