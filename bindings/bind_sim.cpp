// Bindings of cpp/sim/: the MuJoCo world, its rendering and its touchscreen. Arrays are numpy
// (float64 vectors and 4x4 poses, uint8 H x W x 3 images); long calls release the GIL.
#include <pybind11/eigen.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include "common.h"
#include "sim/offscreen_context.h"
#include "sim/world.h"

using namespace baxter::sim;

namespace {

Eigen::VectorXd vector_from(const py::handle& h, const char* what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 1) throw std::invalid_argument(std::string(what) + " must be a 1-D array of numbers");
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

py::dict config_dict(const TouchscreenConfig& c) {
  py::dict d;
  d["down_force"] = c.down_force;
  d["up_force"] = c.up_force;
  d["unsafe_force"] = c.unsafe_force;
  d["pixels_per_css_pixel"] = c.pixels_per_css_pixel;
  d["swipe_threshold_css"] = c.swipe_threshold_css;
  d["board"] = py::make_tuple(c.board_x0, c.board_y0, c.board_x1, c.board_y1);
  return d;
}

void configure(World& w, const py::dict& d) {
  TouchscreenConfig c = w.touchscreen().config();
  for (auto item : d) {
    std::string k = py::str(item.first);
    if (k == "down_force") c.down_force = item.second.cast<double>();
    else if (k == "up_force") c.up_force = item.second.cast<double>();
    else if (k == "unsafe_force") c.unsafe_force = item.second.cast<double>();
    else if (k == "pixels_per_css_pixel") c.pixels_per_css_pixel = item.second.cast<double>();
    else if (k == "swipe_threshold_css") c.swipe_threshold_css = item.second.cast<double>();
    else if (k == "board") {
      auto b = item.second.cast<std::vector<double>>();
      if (b.size() != 4) throw std::invalid_argument("board must be (x0, y0, x1, y1) in screen pixels");
      c.board_x0 = b[0], c.board_y0 = b[1], c.board_x1 = b[2], c.board_y1 = b[3];
    } else {
      throw std::invalid_argument("unknown touchscreen setting '" + k +
                                  "' (known: down_force, up_force, unsafe_force, pixels_per_css_pixel, "
                                  "swipe_threshold_css, board)");
    }
  }
  w.touchscreen().set_config(c);
}

}  // namespace

py::dict touch_dict(const baxter::sim::Touch& t) {
  py::dict d;
  d["time_down"] = t.time_down;
  d["time_up"] = t.time_up;
  d["x_down"] = t.x_down;
  d["y_down"] = t.y_down;
  d["x_up"] = t.x_up;
  d["y_up"] = t.y_up;
  d["peak_force"] = t.peak_force;
  d["samples"] = t.samples;
  d["started_on_board"] = t.started_on_board;
  d["ended_at_edge"] = t.ended_at_edge;
  d["unsafe"] = t.unsafe;
  d["gesture"] = t.gesture;
  return d;
}

void bind_sim(py::module_& m) {
  m.attr("available") = true;
  m.attr("egl_available") = OffscreenContext::egl_available();
  py::register_exception<MujocoError>(m, "MujocoError", PyExc_RuntimeError);
  m.def("viewing_qpos", &viewing_qpos, "The scene's viewing pose of the 7 arm joints (sim.VIEWING_Q).");
  m.def("gesture_of", &Touchscreen::gesture_of, py::arg("dx_css"), py::arg("dy_css"), py::arg("threshold_css") = 10.0,
        "The original game's swipe rule: 0 up, 1 right, 2 down, 3 left, or -1 for none.");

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
      .def("render", [](World& w, const std::string& camera, int width, int height) {
        std::vector<std::uint8_t> img;
        {
          py::gil_scoped_release release;
          img = w.render(camera, width, height);
        }
        py::array_t<std::uint8_t> out({height, width, 3});
        std::memcpy(out.mutable_data(), img.data(), img.size());
        return out;
      }, py::arg("camera"), py::arg("width"), py::arg("height"))
      .def("set_screen_texture", [](World& w, const py::handle& h) {
        auto a = py::array_t<std::uint8_t, py::array::c_style>::ensure(h);
        if (!a || a.ndim() != 3 || a.shape(2) != 3) {
          throw std::invalid_argument("screen texture must be a uint8 array of shape (height, width, 3)");
        }
        w.set_screen_texture(a.data(), int(a.shape(1)), int(a.shape(0)));
      }, py::arg("rgb"))
      .def("touch_config", [](const World& w) { return config_dict(w.touchscreen().config()); })
      .def("configure_touchscreen", &configure, py::arg("settings"))
      .def("touch_samples", [](const World& w) {
        const auto& s = w.touchscreen().samples();
        py::array_t<double> out({py::ssize_t(s.size()), py::ssize_t(4)});
        double* p = out.mutable_data();
        for (const auto& x : s) *p++ = x.time, *p++ = x.x, *p++ = x.y, *p++ = x.force;
        return out;
      }, "N x 4 float64: time (s), x, y (screen px), normal force (N) of every step in contact.")
      .def("touches", [](const World& w, std::size_t start) {
        py::list out;
        const auto& t = w.touchscreen().touches();
        for (std::size_t i = start; i < t.size(); ++i) out.append(touch_dict(t[i]));
        return out;
      }, py::arg("start") = 0, "Completed touches from index `start` on, as dicts.")
      .def_property_readonly("touch_count", [](const World& w) { return w.touchscreen().touches().size(); })
      .def_property_readonly("touching", [](const World& w) { return w.touchscreen().touching(); })
      .def("clear_touch_log", [](World& w) { w.touchscreen().clear(); })
      .def("world_to_pixel", [](const World& w, const Eigen::Vector3d& p) {
        auto px = w.touchscreen().world_to_pixel(w.data(), p.data());
        return py::make_tuple(px[0], px[1]);
      }, py::arg("point"), "A world point projected onto the screen plane, in screen pixels.");
}
