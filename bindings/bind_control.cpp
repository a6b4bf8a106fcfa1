// Bindings of cpp/control/: the swipe planner (iLQR over the MuJoCo world) and its execution with
// feedback. numpy in and out; planning and execution release the GIL.
#include <pybind11/eigen.h>

#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "common.h"
#include "control/swipe/execution.h"
#include "control/swipe/planner.h"
#include "sim/world.h"

using namespace baxter::control;

namespace {

py::array_t<double> stack(const std::vector<Eigen::VectorXd>& rows) {
  const py::ssize_t n = static_cast<py::ssize_t>(rows.size());
  const py::ssize_t m = rows.empty() ? 0 : static_cast<py::ssize_t>(rows[0].size());
  py::array_t<double> out({n, m});
  double* p = out.mutable_data();
  for (const auto& r : rows) p = std::copy(r.data(), r.data() + m, p);
  return out;
}

py::array_t<double> stack3(const std::vector<Eigen::Vector3d>& rows) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), py::ssize_t(3)});
  double* p = out.mutable_data();
  for (const auto& r : rows) p = std::copy(r.data(), r.data() + 3, p);
  return out;
}

py::array_t<double> gains(const std::vector<Eigen::MatrixXd>& K) {
  const py::ssize_t n = static_cast<py::ssize_t>(K.size());
  const py::ssize_t r = n ? K[0].rows() : 0, c = n ? K[0].cols() : 0;
  py::array_t<double> out({n, r, c});
  double* p = out.mutable_data();
  for (const auto& k : K) {
    for (py::ssize_t i = 0; i < r; ++i)
      for (py::ssize_t j = 0; j < c; ++j) *p++ = k(i, j);
  }
  return out;
}

// The planner bound to one World (kept alive by the Python object).
struct BoundPlanner {
  baxter::sim::World* world;
  std::unique_ptr<SwipePlanner> planner;
};

BoardRect board_of(const baxter::sim::World& w) {
  const auto& c = w.touchscreen().config();
  return BoardRect{c.board_x0, c.board_y0, c.board_x1, c.board_y1};
}

}  // namespace

void bind_control(py::module_& m) {
  m.attr("available") = true;
  py::register_exception<UnreachableWaypoint>(m, "UnreachableWaypoint", PyExc_ValueError);

  m.def("parse_direction", [](const std::string& s) { return static_cast<int>(parse_swipe_direction(s)); },
        py::arg("direction"), "up/right/down/left (or 0-3) -> 0..3; ValueError otherwise.");

  py::class_<SwipePlan>(m, "SwipePlan", "A planned swipe: nominal trajectory, feedback gains, diagnostics.")
      .def_property_readonly("direction", [](const SwipePlan& p) { return static_cast<int>(p.reference.direction); })
      .def_property_readonly("x", [](const SwipePlan& p) { return stack(p.ilqr.x); },
                             "(N+1) x 21: q, qdot, q_target of the nominal trajectory")
      .def_property_readonly("u", [](const SwipePlan& p) { return stack(p.ilqr.u); }, "N x 7 target increments")
      .def_property_readonly("K", [](const SwipePlan& p) { return gains(p.ilqr.K); }, "N x 7 x 21 feedback gains")
      .def_property_readonly("cost", [](const SwipePlan& p) { return p.ilqr.cost; },
                             "total cost of the initial rollout and after each accepted iteration")
      .def_property_readonly("status", [](const SwipePlan& p) { return std::string(to_string(p.ilqr.status)); })
      .def_property_readonly("iterations", [](const SwipePlan& p) { return p.ilqr.diagnostics.iterations; })
      .def_property_readonly("accepted_iterations",
                             [](const SwipePlan& p) { return p.ilqr.diagnostics.accepted_iterations; })
      .def_property_readonly("mu", [](const SwipePlan& p) { return p.ilqr.diagnostics.mu; })
      .def_property_readonly("timings", [](const SwipePlan& p) {
        const auto& d = p.ilqr.diagnostics;
        py::dict t;
        t["linearize_s"] = d.time_linearize_s;
        t["cost_derivatives_s"] = d.time_cost_derivatives_s;
        t["backward_s"] = d.time_backward_s;
        t["forward_s"] = d.time_forward_s;
        t["ilqr_s"] = d.time_total_s;
        t["solve_s"] = p.solve_s;
        t["rollouts"] = d.rollouts;
        t["aborted_rollouts"] = d.aborted_rollouts;
        t["linearized_knots"] = d.linearized_knots;
        t["interpolated_knots"] = d.interpolated_knots;
        t["step_size"] = d.step_size;
        t["expected_decrease"] = d.expected_decrease;
        return t;
      })
      .def_property_readonly("solve_s", [](const SwipePlan& p) { return p.solve_s; })
      .def_property_readonly("warnings", [](const SwipePlan& p) { return p.warnings; })
      .def_property_readonly("cost_terms", [](const SwipePlan& p) {
        py::dict d;
        for (const auto& [name, value] : p.cost_terms) d[py::str(name)] = value;
        return d;
      })
      .def_property_readonly("reference_tip", [](const SwipePlan& p) { return stack3(p.reference.tip); },
                             "(N+1) x 3 reference stylus-tip positions")
      .def_property_readonly("phases", [](const SwipePlan& p) {
        std::vector<int> ph;
        for (auto s : p.reference.phase) ph.push_back(static_cast<int>(s));
        return ph;
      }, "per knot: 0 approach, 1 descend, 2 contact, 3 lift, 4 hold")
      .def_property_readonly("polyline", [](const SwipePlan& p) { return stack3(p.reference.polyline()); },
                             "5 x 3 waypoints: hover, touch start, midway, touch end, lift off")
      .def_property_readonly("waypoints", [](const SwipePlan& p) {
        py::list l;
        for (const auto& w : p.reference.waypoints) l.append(py::make_tuple(w.name, w.position, w.knot));
        return l;
      })
      .def_property_readonly("screen", [](const SwipePlan& p) {
        const auto& s = p.reference.screen;
        py::dict d;
        d["center"] = s.center;
        d["right"] = s.right;
        d["up"] = s.up;
        d["normal"] = s.normal;
        d["half_size"] = py::make_tuple(s.half_width, s.half_height);
        d["size_px"] = py::make_tuple(s.width_px, s.height_px);
        return d;
      })
      .def_property_readonly("start_px", [](const SwipePlan& p) { return p.reference.start_px; })
      .def_property_readonly("end_px", [](const SwipePlan& p) { return p.reference.end_px; })
      .def_property_readonly("predicted_tip", [](const SwipePlan& p) { return stack3(p.predicted_tip); })
      .def_property_readonly("predicted_force", [](const SwipePlan& p) { return p.predicted_force; })
      .def_property_readonly("knot_duration", [](const SwipePlan& p) { return p.substeps * 0.002; });

  py::class_<BoundPlanner>(m, "SwipePlanner", "iLQR swipe planner on a World's model (cpp/control).")
      .def(py::init([](baxter::sim::World& world, int threads, int max_iterations, int linearized_substeps,
                       double swipe_length, bool prune_collisions, const py::dict& ilqr, bool gate_contacts) {
             if (threads < 1) throw std::invalid_argument("threads must be >= 1");
             if (max_iterations < 0) throw std::invalid_argument("max_iterations must be >= 0");
             SwipePlannerSettings s;
             s.ilqr.threads = threads;
             s.ilqr.max_iterations = max_iterations;
             s.dynamics.gate_contacts = gate_contacts;
             s.dynamics.linearized_substeps = linearized_substeps;
             s.task.swipe_length = swipe_length;
             if (!prune_collisions) s.collision_bodies.clear();
             // IlqrSettings fields by name (the C++ struct's), for experiments from Python.
             for (const auto& item : ilqr) {
               const std::string key = py::str(item.first);
               const py::handle v = item.second;
               if (key == "mu_min") s.ilqr.mu_min = v.cast<double>();
               else if (key == "mu_max") s.ilqr.mu_max = v.cast<double>();
               else if (key == "mu_factor") s.ilqr.mu_factor = v.cast<double>();
               else if (key == "cost_tolerance") s.ilqr.cost_tolerance = v.cast<double>();
               else if (key == "min_improvement_ratio") s.ilqr.min_improvement_ratio = v.cast<double>();
               else if (key == "max_rejected_line_searches") s.ilqr.max_rejected_line_searches = v.cast<int>();
               else if (key == "line_search_batch") s.ilqr.line_search_batch = v.cast<int>();
               else if (key == "derivative_skip") s.ilqr.derivative_skip = v.cast<int>();
               else if (key == "derivative_interpolation_tolerance") {
                 s.ilqr.derivative_interpolation_tolerance = v.cast<double>();
               }
               else if (key == "line_search_steps") s.ilqr.line_search_steps = v.cast<std::vector<double>>();
               else throw std::invalid_argument("SwipePlanner: unknown iLQR setting '" + key + "'");
             }
             auto b = std::make_unique<BoundPlanner>();
             b->world = &world;
             b->planner = std::make_unique<SwipePlanner>(world.model(), s);
             return b;
           }),
           py::arg("world"), py::arg("threads") = 2, py::arg("max_iterations") = 15,
           py::arg("linearized_substeps") = 1, py::arg("swipe_length") = 0.024, py::arg("prune_collisions") = true,
           py::arg("ilqr") = py::dict(), py::arg("gate_contacts") = true, py::keep_alive<1, 2>())
      .def("plan", [](BoundPlanner& b, const std::string& direction) {
        const SwipeDirection d = parse_swipe_direction(direction);
        const BoardRect board = board_of(*b.world);
        const int w = b.world->screen_width_px(), h = b.world->screen_height_px();
        py::gil_scoped_release release;
        return b.planner->plan(b.world->data(), d, board, w, h);
      }, py::arg("direction"), "Plans a swipe from the world's current state (UnreachableWaypoint if out of reach).")
      .def("replan", [](BoundPlanner& b, const SwipePlan& previous, int knots_elapsed, int max_iterations) {
        if (knots_elapsed < 0 || knots_elapsed >= static_cast<int>(previous.ilqr.u.size())) {
          throw std::invalid_argument("knots_elapsed must be in [0, horizon)");
        }
        py::gil_scoped_release release;
        return b.planner->replan(b.world->data(), previous, knots_elapsed, max_iterations);
      }, py::arg("previous"), py::arg("knots_elapsed") = 0, py::arg("max_iterations") = 3,
         "Warm re-solve from the world's current state, seeded by `previous` shifted by knots_elapsed.");

  m.def("execute", [](baxter::sim::World& world, const SwipePlan& plan, bool feedback) {
    SwipeExecution e;
    {
      py::gil_scoped_release release;
      e = execute_swipe(world, plan, feedback);
    }
    py::dict d;
    d["time"] = e.time;
    d["tip"] = stack3(e.tip);
    d["force"] = e.force;
    {
      py::array_t<double> q({static_cast<py::ssize_t>(e.qpos.size()),
                             static_cast<py::ssize_t>(e.qpos.empty() ? 0 : e.qpos[0].size())});
      double* qp = q.mutable_data();
      for (const auto& v : e.qpos)
        for (Eigen::Index i = 0; i < v.size(); ++i) *qp++ = v[i];
      d["qpos"] = q;
    }
    py::list touches;
    for (const auto& t : e.touches) touches.append(touch_dict(t));
    d["touches"] = touches;
    d["gesture"] = e.gesture;
    d["registered_intended"] = e.registered_intended;
    d["still_touching"] = e.still_touching;
    d["peak_force"] = e.peak_force;
    d["unsafe_force"] = e.unsafe_force;
    d["other_contact_steps"] = e.other_contact_steps;
    d["contact_steps"] = e.contact_steps;
    d["tracking_rms_m"] = e.tracking_rms_m;
    d["tracking_max_m"] = e.tracking_max_m;
    d["tracking_plane_rms_m"] = e.tracking_plane_rms_m;
    d["tracking_plane_max_m"] = e.tracking_plane_max_m;
    d["error"] = e.error;
    return d;
  }, py::arg("world"), py::arg("plan"), py::arg("feedback") = true,
     "Executes a plan in the world with u = u_bar + K (x - x_bar); returns what happened.");
}
