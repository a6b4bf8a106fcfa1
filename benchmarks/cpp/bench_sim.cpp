// MuJoCo world throughput, single-threaded. Prints JSON:
//   step_free_per_s        World::step, the arm holding the viewing pose (no contact)
//   step_contact_per_s     World::step with the stylus pressed on the screen (touchscreen active)
//   raw_mj_step_per_s      bare mj_step on the same model and state: the baseline for our per-step
//                          checks (warnings, NaN, touchscreen)
//   render_<camera>_<w>x<h>_fps   World::render (scene update, render, read-back, flip)
//   raw_render_fps         bare mjv_updateScene + mjr_render + mjr_readPixels, hand camera 320x240,
//                          in a context of our own: the baseline for World::render's overhead
// Physics: thread CPU time. Rendering: wall time (OSMesa rasterizes on this thread, LP_NUM_THREADS=0).
// Usage: bench_sim [seconds_per_measurement=1.0]
#include <mujoco/mujoco.h>
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "sim/mujoco_errors.h"
#include "sim/offscreen_context.h"
#include "sim/world.h"

using namespace baxter::sim;

namespace {

double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
double wall_now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd q(v.size());
  int i = 0;
  for (double x : v) q[i++] = x;
  return q;
}

// Steps per CPU second of `fn(n)`, best of 3.
template <class F>
double steps_per_s(F&& fn, double seconds) {
  double best = 0;
  for (int rep = 0; rep < 3; ++rep) {
    long n = 0;
    double t0 = cpu_now(), t = t0;
    while (t - t0 < seconds / 3) {
      fn(100);
      n += 100;
      t = cpu_now();
    }
    best = std::max(best, n / (t - t0));
  }
  return best;
}

template <class F>
double frames_per_s(F&& fn, double seconds) {
  fn();  // warm: shaders, texture upload
  long n = 0;
  double t0 = wall_now(), t = t0;
  while (t - t0 < seconds) {
    fn();
    ++n;
    t = wall_now();
  }
  return n / (t - t0);
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 1.0;
  const std::string scene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";
  const Eigen::VectorXd viewing = viewing_qpos();
  // The stylus tip 1.2 mm below the glass over the board's centre (StylusIK in python/baxter2048/sim.py).
  const Eigen::VectorXd pressed = vec({0.5449, -0.278, 0.049, 1.1491, -0.0731, 0.7013, 0.0});

  World world(scene);
  world.set_qpos(viewing);
  const double free = steps_per_s([&](int n) { world.step(n); }, seconds);

  mjModel* m = world.model();
  mjData* d = world.data();
  const double raw = steps_per_s([&](int n) { for (int i = 0; i < n; ++i) mj_step(m, d); }, seconds);

  world.set_qpos(pressed);
  world.step(300);
  const bool touching = world.touchscreen().touching();
  const double contact = steps_per_s([&](int n) { world.step(n); }, seconds);

  world.set_qpos(viewing);
  std::printf("{\n  \"step_free_per_s\": %.0f,\n  \"step_contact_per_s\": %.0f,\n  \"raw_mj_step_per_s\": %.0f,\n"
              "  \"touching_during_contact_run\": %s,\n",
              free, contact, raw, touching ? "true" : "false");
  struct Case { const char* camera; int w, h; };
  const Case cases[] = {{"right_hand_camera", 320, 240}, {"right_hand_camera", 640, 400}, {"overview", 320, 240},
                        {"overview", 640, 480}};
  for (const Case& c : cases) {
    double fps = frames_per_s([&] { world.render(c.camera, c.w, c.h); }, seconds);
    std::printf("  \"render_%s_%dx%d_fps\": %.1f,\n", c.camera, c.w, c.h, fps);
  }

  // Baseline: MuJoCo's own render path, no World around it.
  auto gl = OffscreenContext::create();
  mjvScene scn;
  mjvOption opt;
  mjvCamera cam;
  mjrContext con;
  mjv_defaultScene(&scn);
  mjv_defaultOption(&opt);
  mjv_defaultCamera(&cam);
  mjr_defaultContext(&con);
  mjv_makeScene(m, &scn, 2000);
  mjr_makeContext(m, &con, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &con);
  cam.type = mjCAMERA_FIXED;
  cam.fixedcamid = mj_name2id(m, mjOBJ_CAMERA, "right_hand_camera");
  std::vector<unsigned char> rgb(320 * 240 * 3);
  mjrRect vp = {0, 0, 320, 240};
  double raw_fps = frames_per_s([&] {
    gl->make_current();
    mjv_updateScene(m, d, &opt, nullptr, &cam, mjCAT_ALL, &scn);
    mjr_render(vp, &scn, &con);
    mjr_readPixels(rgb.data(), nullptr, vp, &con);
  }, seconds);
  mjr_freeContext(&con);
  mjv_freeScene(&scn);
  std::printf("  \"raw_render_fps\": %.1f,\n  \"backend\": \"%s\"\n}\n", raw_fps, world.render_backend().c_str());
  return 0;
}
