// Bindings of cpp/sim/: the MuJoCo world, its rendering, its touchscreen and the screen's frame.
// Arrays are numpy (float64 vectors and 4x4 poses, uint8 H x W x 3 images); settings and touches are
// the C++ structs themselves; long calls release the GIL. A World is used by one thread at a time: a
// call from another thread while one is inside it raises ConcurrentUseError (cpp/sim/single_user.h).
#include <pybind11/eigen.h>
#include <pybind11/operators.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "common.h"
#include "sim/offscreen_context.h"
#include "sim/screen_frame.h"
#include "sim/world.h"

using namespace baxter::sim;

namespace {

Eigen::VectorXd vector_from(const py::handle& h, const char* what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 1) throw std::invalid_argument(std::string(what) + " must be a 1-D array of numbers");
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

// Applies f to every `in`-vector along the last axis of `points` (shape (..., in)), giving (..., out).
template <int In, int Out, typename F>
py::array_t<double> map_points(const py::handle& points, const char* what, F f) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points);
  if (!a || a.ndim() < 1 || a.shape(a.ndim() - 1) != In) {
    throw std::invalid_argument(std::string(what) + " must be an array of shape (" + std::to_string(In) + ",) or (N, " +
                                std::to_string(In) + ")");
  }
  std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim());
  shape.back() = Out;
  py::array_t<double> out(shape);
  const py::ssize_t n = a.size() / In;
  const double* p = a.data();
  double* q = out.mutable_data();
  for (py::ssize_t i = 0; i < n; ++i) {
    const Eigen::Matrix<double, Out, 1> r = f(Eigen::Map<const Eigen::Matrix<double, In, 1>>(p + In * i));
    std::copy(r.data(), r.data() + Out, q + Out * i);
  }
  return out;
}

}  // namespace

void bind_sim(py::module_& m) {
  m.attr("egl_available") = OffscreenContext::egl_available();
  py::register_exception<MujocoError>(m, "MujocoError", PyExc_RuntimeError);
  py::register_exception<ConcurrentUse>(m, "ConcurrentUseError", PyExc_RuntimeError);
  m.def("viewing_qpos", &viewing_qpos, "The scene's viewing pose of the 7 arm joints (sim.VIEWING_Q).");
  m.def("gesture_of", &Touchscreen::gesture_of, py::arg("dx_css"), py::arg("dy_css"), py::arg("threshold_css") = 10.0,
        "The original game's swipe rule: a Direction's number (0 up, 1 right, 2 down, 3 left), or -1 for none.");

  py::class_<ScreenFrame>(m, "ScreenFrame",
                          "The glass in world coordinates (cpp/sim/screen_frame.h): its pose, size and pixel grid, "
                          "pixels (x right, y down) <-> world points both ways.")
      .def(py::init<>())
      .def_readwrite("center", &ScreenFrame::center, "centre of the glass' outer surface (m)")
      .def_readwrite("right", &ScreenFrame::right)
      .def_readwrite("up", &ScreenFrame::up)
      .def_readwrite("normal", &ScreenFrame::normal, "out of the glass")
      .def_readwrite("half_width", &ScreenFrame::half_width)
      .def_readwrite("half_height", &ScreenFrame::half_height)
      .def_readwrite("width_px", &ScreenFrame::width_px)
      .def_readwrite("height_px", &ScreenFrame::height_px)
      .def("pixel_to_world", [](const ScreenFrame& s, const py::handle& px, double height_above) {
        return map_points<2, 3>(px, "pixels", [&](const Eigen::Vector2d& p) {
          return s.pixel_to_world(p.x(), p.y(), height_above);
        });
      }, py::arg("pixels"), py::arg("height_above") = 0.0,
         "(x, y) or N x 2 screen pixels -> 3 or N x 3 world points `height_above` m above the glass.")
      .def("world_to_pixel", [](const ScreenFrame& s, const py::handle& points) {
        return map_points<3, 2>(points, "points", [&](const Eigen::Vector3d& p) { return s.world_to_pixel(p); });
      }, py::arg("points"), "3 or N x 3 world points -> (x, y) or N x 2 screen pixels (projected, not clipped).")
      .def("__repr__", [](const ScreenFrame& s) {
        return "ScreenFrame(center=(" + std::to_string(s.center.x()) + ", " + std::to_string(s.center.y()) + ", " +
               std::to_string(s.center.z()) + "), " + std::to_string(s.width_px) + " x " +
               std::to_string(s.height_px) + " px)";
      });

  py::class_<TouchscreenConfig>(m, "TouchscreenConfig", "The touchscreen's thresholds and board (cpp/sim/touchscreen.h).")
      .def(py::init<>())
      .def_readwrite("down_force", &TouchscreenConfig::down_force, "N: a touch starts at this normal force ...")
      .def_readwrite("up_force", &TouchscreenConfig::up_force, "N: ... and ends below this")
      .def_readwrite("unsafe_force", &TouchscreenConfig::unsafe_force, "N: a touch above this is flagged unsafe")
      .def_readwrite("pixels_per_css_pixel", &TouchscreenConfig::pixels_per_css_pixel)
      .def_readwrite("swipe_threshold_css", &TouchscreenConfig::swipe_threshold_css)
      .def_readwrite("board_x0", &TouchscreenConfig::board_x0)
      .def_readwrite("board_y0", &TouchscreenConfig::board_y0)
      .def_readwrite("board_x1", &TouchscreenConfig::board_x1, "negative: the screen's width")
      .def_readwrite("board_y1", &TouchscreenConfig::board_y1, "negative: the screen's height")
      .def_property("board", [](const TouchscreenConfig& c) {
        return py::make_tuple(c.board_x0, c.board_y0, c.board_x1, c.board_y1);
      }, [](TouchscreenConfig& c, const std::vector<double>& b) {
        if (b.size() != 4) throw std::invalid_argument("board must be (x0, y0, x1, y1) in screen pixels");
        c.board_x0 = b[0], c.board_y0 = b[1], c.board_x1 = b[2], c.board_y1 = b[3];
      }, "(x0, y0, x1, y1): the board's rectangle in screen pixels, where a touch must start");

  py::class_<Touch>(m, "Touch", "One touch of the stylus on the screen, from touch-down to touch-up (screen px, s, N).")
      .def(py::init<>())
      .def_readwrite("index", &Touch::index, "its place in the world's touch log")
      .def_readwrite("time_down", &Touch::time_down)
      .def_readwrite("time_up", &Touch::time_up)
      .def_readwrite("x_down", &Touch::x_down)
      .def_readwrite("y_down", &Touch::y_down)
      .def_readwrite("x_up", &Touch::x_up)
      .def_readwrite("y_up", &Touch::y_up)
      .def_readwrite("peak_force", &Touch::peak_force)
      .def_readwrite("samples", &Touch::samples)
      .def_readwrite("started_on_board", &Touch::started_on_board)
      .def_readwrite("ended_at_edge", &Touch::ended_at_edge)
      .def_readwrite("unsafe", &Touch::unsafe)
      .def_readwrite("gesture", &Touch::gesture, "a Direction's number, or -1 for none")
      .def_property_readonly("direction", [](const Touch& t) -> py::object {
        if (t.gesture == kNoGesture) return py::none();
        return py::str(baxter::game::direction_name(t.gesture));
      }, "'up', 'right', 'down', 'left', or None")
      .def(py::self == py::self)
      .def("__repr__", [](const Touch& t) {
        return "Touch(index=" + std::to_string(t.index) + ", gesture=" + std::to_string(t.gesture) + ", from (" +
               std::to_string(t.x_down) + ", " + std::to_string(t.y_down) + ") to (" + std::to_string(t.x_up) + ", " +
               std::to_string(t.y_up) + ") px, peak " + std::to_string(t.peak_force) + " N)";
      });

  py::class_<TouchPanel>(m, "TouchPanel",
                         "How the phone's panel reports touches (cpp/sim/touchscreen.h); the default is the model's "
                         "exact touchscreen.")
      .def(py::init<>())
      .def_readwrite("report_hz", &TouchPanel::report_hz, "reports a second; 0: every physics step")
      .def_readwrite("latency_s", &TouchPanel::latency_s)
      .def_readwrite("jitter_px", &TouchPanel::jitter_px, "each report's x and y off by up to this (uniform)")
      .def_readwrite("down_force_scale", &TouchPanel::down_force_scale, "touch-down threshold / down_force")
      .def_readwrite("drop_prob", &TouchPanel::drop_prob, "probability a touch is lost")
      .def_readwrite("split_prob", &TouchPanel::split_prob, "probability a touch is reported as two")
      .def_readwrite("seed", &TouchPanel::seed)
      .def_property_readonly("exact", &TouchPanel::exact);

  py::class_<JointLoopConfig>(m, "JointLoopConfig",
                              "Baxter's joint loop between the commands and the servos (cpp/sim/joint_loop.h); the "
                              "default is the model's exact loop.")
      .def(py::init<>())
      .def_readwrite("command_hz", &JointLoopConfig::command_hz, "0: the command reaches the servo every step")
      .def_readwrite("latency_s", &JointLoopConfig::latency_s)
      .def_readwrite("backlash_rad", &JointLoopConfig::backlash_rad, "dead band, full width")
      .def_readwrite("encoder_noise_rad", &JointLoopConfig::encoder_noise_rad, "standard deviation")
      .def_readwrite("seed", &JointLoopConfig::seed)
      .def_property_readonly("exact", &JointLoopConfig::exact);

  py::class_<BodyReality>(m, "BodyReality",
                          "The true arm and glass against the model (cpp/sim/body_reality.h); the default changes "
                          "nothing.")
      .def(py::init<>())
      .def_readwrite("mass_scale", &BodyReality::mass_scale)
      .def_readwrite("com_offset_m", &BodyReality::com_offset_m)
      .def_readwrite("com_seed", &BodyReality::com_seed)
      .def_readwrite("damping_scale", &BodyReality::damping_scale)
      .def_readwrite("servo_scale", &BodyReality::servo_scale)
      .def_readwrite("tip_stiffness_scale", &BodyReality::tip_stiffness_scale)
      .def_readwrite("tip_damping_scale", &BodyReality::tip_damping_scale)
      .def_readwrite("glass_friction", &BodyReality::glass_friction, "< 0: the model's");

  py::class_<World>(m, "World", "The MuJoCo world (see cpp/sim/world.h).")
      .def(py::init<const std::string&>(), py::arg("scene_path"))
      .def_property_readonly("scene_path", &World::scene_path)
      .def_property_readonly("nq", &World::nq)
      .def_property_readonly("nv", &World::nv)
      .def_property_readonly("nu", &World::nu)
      .def_property_readonly("timestep", &World::timestep)
      .def_property_readonly("time", &World::time)
      .def_property_readonly("actuator_names", &World::actuator_names)
      .def_property_readonly("ctrl_range", &World::ctrl_range)
      .def_property_readonly("camera_names", &World::camera_names)
      .def_property_readonly("screen_size", [](const World& w) {
        return py::make_tuple(w.screen_width_px(), w.screen_height_px());
      })
      .def_property_readonly("screen_half_size", [](const World& w) {
        const double* s = w.model()->geom_size + 3 * w.touchscreen().screen_geom();
        return py::make_tuple(s[0], s[1], s[2]);
      }, "Half sizes (m) of the glass box: x = screen right, y = screen up, z = out of the glass.")
      .def("geom_size", [](const World& w, const std::string& geom) {
        const int id = mj_name2id(w.model(), mjOBJ_GEOM, geom.c_str());
        if (id < 0) throw std::invalid_argument("no geom named '" + geom + "' in " + w.scene_path());
        const double* s = w.model()->geom_size + 3 * id;
        return Eigen::Vector3d(s[0], s[1], s[2]);
      }, py::arg("geom"), "The geom's size parameters (a box: its half extents along its own axes, m).")
      .def_property_readonly("screen_frame", &World::screen_frame, "The screen's true frame now (a ScreenFrame).")
      .def_property_readonly("servo_gains", [](const World& w) {
        const mjModel* m = w.model();
        Eigen::MatrixX2d g(m->nu, 2);
        for (int i = 0; i < m->nu; ++i) g(i, 0) = -m->actuator_biasprm[mjNBIAS * i + 1], g(i, 1) = -m->actuator_biasprm[mjNBIAS * i + 2];
        return g;
      }, "nu x 2: (kp, kv) of each position servo: force = kp (ctrl - q) - kv qdot.")
      .def_property_readonly("max_render_size", [](const World& w) {
        return py::make_tuple(w.max_render_width(), w.max_render_height());
      })
      .def_property_readonly("render_backend", &World::render_backend)
      .def_property_readonly("render_dropped", &World::render_dropped,
                             "Geoms the last render left out as hidden (the same frame; "
                             "BAXTER2048_DRAW_HIDDEN=1 at the first render: none).")
      .def_property_readonly("screen_upload", &World::screen_upload,
                             "How the screen texture reaches GL: 'partial' (the changed rectangles), 'full' "
                             "(mjr_uploadTexture), '' until the first render.")
      .def("set_ctrl", [](World& w, const py::handle& c) { w.set_ctrl(vector_from(c, "ctrl")); }, py::arg("ctrl"))
      .def("step", [](World& w, int n) {
        py::gil_scoped_release release;
        w.step(n);
      }, py::arg("n") = 1)
      .def("get_state", [](const World& w) {
        WorldState s = w.state();
        return py::make_tuple(s.time, s.qpos, s.qvel, s.ctrl);
      })
      .def("set_state", [](World& w, double time, const py::handle& qpos, const py::handle& qvel, const py::handle& ctrl) {
        WorldState s;
        s.time = time;
        s.qpos = vector_from(qpos, "qpos");
        s.qvel = vector_from(qvel, "qvel");
        s.ctrl = vector_from(ctrl, "ctrl");
        w.set_state(s);
      }, py::arg("time"), py::arg("qpos"), py::arg("qvel"), py::arg("ctrl"))
      .def("set_qpos", [](World& w, const py::handle& q) { w.set_qpos(vector_from(q, "qpos")); }, py::arg("qpos"))
      .def("reset", &World::reset)
      .def("body_pose", &World::body_pose, py::arg("body"))
      .def("geom_pose", &World::geom_pose, py::arg("geom"))
      .def("camera_pose", &World::camera_pose, py::arg("camera"))
      .def("camera_intrinsics", &World::camera_intrinsics, py::arg("camera"), py::arg("width"), py::arg("height"))
      .def("set_body_pose", &World::set_body_pose, py::arg("body"), py::arg("pose"),
           "Places a body without joints (the phone; its children follow) at a 4x4 pose in the world frame.")
      .def("camera_mount", &World::camera_mount, py::arg("camera"), "4x4: the camera's pose in its parent body.")
      .def("set_camera_mount", &World::set_camera_mount, py::arg("camera"), py::arg("pose_in_body"))
      .def("inverse_dynamics", [](const World& w, const py::handle& q, const py::handle& v, const py::handle& a) {
             return w.inverse_dynamics(vector_from(q, "qpos"), vector_from(v, "qvel"), vector_from(a, "qacc"));
           }, py::arg("qpos"), py::arg("qvel"), py::arg("qacc"),
           "The joint torques the actuators must apply for accelerations qacc at (qpos, qvel), without contacts.")
      .def("camera_velocity", &World::camera_velocity, py::arg("camera"),
           "(vx, vy, vz, wx, wy, wz): the camera's linear (m/s) and angular (rad/s) velocity in world axes.")
      .def_property("ambient_light", &World::ambient_light, &World::set_ambient_light,
                    "RGB of the headlight's ambient term (the scene's uniform fill light).")
      .def("render", [](World& w, const std::string& camera, int width, int height) {
        // The frame goes straight into the array handed back (World::render_into: one copy from GL).
        py::array_t<std::uint8_t> out({std::max(height, 0), std::max(width, 0), 3});
        std::uint8_t* buf = out.mutable_data();
        {
          py::gil_scoped_release release;
          w.render_into(camera, width, height, buf);
        }
        return out;
      }, py::arg("camera"), py::arg("width"), py::arg("height"))
      .def("set_screen_texture", [](World& w, const py::handle& h, const py::object& lut) {
        auto a = py::array_t<std::uint8_t, py::array::c_style>::ensure(h);
        if (!a || a.ndim() != 3 || a.shape(2) != 3) {
          throw std::invalid_argument("screen texture must be a uint8 array of shape (height, width, 3)");
        }
        py::array_t<std::uint8_t, py::array::c_style> table;
        if (!lut.is_none()) {
          table = py::array_t<std::uint8_t, py::array::c_style>::ensure(lut);
          if (!table || table.ndim() != 1 || table.shape(0) != 256) {
            throw std::invalid_argument("set_screen_texture: lut must be a uint8 array of 256 entries");
          }
        }
        w.set_screen_texture(a.data(), int(a.shape(1)), int(a.shape(0)), lut.is_none() ? nullptr : table.data());
      }, py::arg("rgb"), py::arg("lut") = py::none(),
         "Replaces the screen's picture (H x W x 3 uint8), each byte through `lut` (256 uint8) if given.")
      .def_property("touch_config", [](const World& w) {
                      auto use = w.claim("touch_config");
                      return w.touchscreen().config();
                    },
                    [](World& w, const TouchscreenConfig& c) {
                      auto use = w.claim("touch_config");
                      w.touchscreen().set_config(c);
                    },
                    "The touchscreen's TouchscreenConfig (a copy; assign one to change it: ValueError if inconsistent).")
      .def("touch_samples", [](const World& w) {
        auto use = w.claim("touch_samples");
        const auto& s = w.touchscreen().samples();
        py::array_t<double> out({py::ssize_t(s.size()), py::ssize_t(4)});
        double* p = out.mutable_data();
        for (const auto& x : s) *p++ = x.time, *p++ = x.x, *p++ = x.y, *p++ = x.force;
        return out;
      }, "N x 4 float64: time (s), x, y (screen px), normal force (N) of every step in contact.")
      .def("touches", [](const World& w, std::size_t start) {
        auto use = w.claim("touches");
        const auto& t = w.touchscreen().touches();
        return std::vector<Touch>(t.begin() + static_cast<long>(std::min(start, t.size())), t.end());
      }, py::arg("start") = 0, "Completed touches from index `start` on.")
      .def_property_readonly("touch_count", [](const World& w) {
        auto use = w.claim("touch_count");
        return w.touchscreen().touches().size();
      })
      .def_property_readonly("touching", [](const World& w) {
        auto use = w.claim("touching");
        return w.touchscreen().touching();
      })
      .def("clear_touch_log", [](World& w) {
        auto use = w.claim("clear_touch_log");
        w.touchscreen().clear();
      })
      .def_property("touch_panel", [](const World& w) {
                      auto use = w.claim("touch_panel");
                      return w.touchscreen().panel();
                    },
                    [](World& w, const TouchPanel& p) {
                      auto use = w.claim("touch_panel");
                      w.touchscreen().set_panel(p);
                    },
                    "The panel's TouchPanel (a copy; assign one to change it: ValueError if out of range).")
      .def("touch_events", [](const World& w) {
        auto use = w.claim("touch_events");
        const TouchEvents& e = w.touchscreen().events();
        py::dict out;
        out["dropped"] = e.dropped;
        out["split"] = e.split;
        out["fault_dropped"] = e.fault_dropped;
        return out;
      }, "{'dropped', 'split', 'fault_dropped'}: what the panel did to touches since the log was cleared.")
      .def("dropped_touches", [](const World& w) {
        auto use = w.claim("dropped_touches");
        return w.touchscreen().dropped();
      }, "The touches the panel lost (they never reached the log).")
      .def("drop_next_swipe", [](World& w, int n) {
        auto use = w.claim("drop_next_swipe");
        w.touchscreen().drop_next_swipe(n);
      }, py::arg("n") = 1, "A fault: the next n touches that start on the board are lost.")
      .def_property_readonly("drops_pending", [](const World& w) {
        auto use = w.claim("drops_pending");
        return w.touchscreen().drops_pending();
      })
      .def("apply_body_reality", &World::apply_body_reality, py::arg("body"),
           "Makes this World's arm and glass the true ones (once; the state is kept).")
      .def_property("joint_loop", &World::joint_loop, &World::set_joint_loop,
                    "Baxter's joint loop (a JointLoopConfig copy; assign one to change it).")
      .def_property_readonly("servo_targets", &World::servo_targets,
                             "What the servos hold now: the commands after the loop's rate and latency.")
      .def("measured_state", [](const World& w) {
        WorldState s = w.measured_state();
        return py::make_tuple(s.time, s.qpos, s.qvel, s.ctrl);
      }, "(time, qpos, qvel, ctrl) as the joint encoders read them (the loop's noise; ctrl = the command).")
      .def("stall_next_motion", &World::stall_next_motion, py::arg("torque_fraction"), py::arg("duration_s"),
           "A fault: the next joint commanded to move keeps torque_fraction of its torque limit for duration_s.")
      .def_property_readonly("stalls", [](const World& w) {
        auto use = w.claim("stalls");
        py::list out;
        for (const auto& s : w.stalls()) {
          py::dict d;
          d["actuator"] = s.actuator;
          d["start"] = s.start;
          d["end"] = s.end;
          d["torque_fraction"] = s.torque_fraction;
          out.append(d);
        }
        return out;
      }, "The stalls begun: [{'actuator', 'start', 'end', 'torque_fraction'}] (world times).")
      .def_property_readonly("stalls_pending", &World::stalls_pending)
      .def_property_readonly("stylus_contact", [](const World& w) -> py::object {
        auto use = w.claim("stylus_contact");
        const mjModel* m = w.model();
        const int tip = w.touchscreen().tip_geom(), screen = w.touchscreen().screen_geom();
        for (int p = 0; p < m->npair; ++p) {
          if (!((m->pair_geom1[p] == tip && m->pair_geom2[p] == screen) ||
                (m->pair_geom1[p] == screen && m->pair_geom2[p] == tip))) {
            continue;
          }
          py::dict d;
          d["solref"] = py::make_tuple(m->pair_solref[mjNREF * p], m->pair_solref[mjNREF * p + 1]);
          d["friction"] = py::make_tuple(m->pair_friction[5 * p], m->pair_friction[5 * p + 1]);
          return d;
        }
        return py::none();
      }, "{'solref': (-stiffness, -damping), 'friction': (sliding, sliding)} of the stylus-glass pair, or None.");
}
