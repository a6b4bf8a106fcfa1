// Bindings of cpp/control/: the settings (plain structs, every field read-write), the swipe planner
// (iLQR over the MuJoCo world), its plans, their execution with feedback and what it measured, and the
// arm's IK. numpy in and out; planning and execution release the GIL.
#include <pybind11/eigen.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "common.h"
#include "control/mujoco/arm_ik.h"
#include "control/swipe/execution.h"
#include "control/swipe/planner.h"
#include "sim/world.h"

using namespace baxter::control;
using baxter::sim::World;

namespace {

// A struct's field, read-write, under its C++ name.
#define FIELD(type, name) def_readwrite(#name, &type::name)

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

// The planner bound to one World (kept alive by the Python object). `screen`: where the planner
// believes the screen is; unset, the world's true frame at each plan.
struct BoundPlanner {
  World* world;
  std::unique_ptr<SwipePlanner> planner;
  std::optional<baxter::sim::ScreenFrame> screen;
};

// The IK bound to one World's model, with its own scratch data (the world's state is untouched).
struct BoundIk {
  std::unique_ptr<ArmIk> ik;
  mjData* scratch = nullptr;
  BoundIk() = default;
  BoundIk(const BoundIk&) = delete;
  ~BoundIk() { mj_deleteData(scratch); }
};

Eigen::VectorXd seed_of(const BoundIk& b, const py::handle& seed) {
  if (seed.is_none()) return 0.5 * (b.ik->lower() + b.ik->upper());
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(seed);
  if (!a || a.ndim() != 1 || a.shape(0) != b.ik->model()->nq) {
    throw std::invalid_argument("seed must be " + std::to_string(b.ik->model()->nq) + " joint angles");
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

BoardRect board_of(const World& w) {
  const auto& c = w.touchscreen().config();
  return BoardRect{c.board_x0, c.board_y0, c.board_x1, c.board_y1};
}

void bind_settings(py::module_& m) {
  py::enum_<FiniteDifferenceMode>(m, "FiniteDifferenceMode")
      .value("FORWARD", FiniteDifferenceMode::kForward)
      .value("CENTRAL", FiniteDifferenceMode::kCentral);
  py::enum_<RegularizationType>(m, "RegularizationType")
      .value("CONTROL", RegularizationType::kControl)
      .value("STATE", RegularizationType::kState);
  py::enum_<SwipeFeedback>(m, "SwipeFeedback", "cpp/control/swipe/execution.h")
      .value("OPEN_LOOP", SwipeFeedback::kOpenLoop)
      .value("FULL", SwipeFeedback::kFull)
      .value("TANGENTIAL", SwipeFeedback::kTangential);
  py::class_<FiniteDifferenceSettings>(m, "FiniteDifferenceSettings", "cpp/control/ilqr/settings.h")
      .def(py::init<>())
      .FIELD(FiniteDifferenceSettings, epsilon)
      .FIELD(FiniteDifferenceSettings, mode);
  py::class_<IlqrSettings>(m, "IlqrSettings", "The iLQR's settings (cpp/control/ilqr/settings.h, defaults explained there).")
      .def(py::init<>())
      .FIELD(IlqrSettings, max_iterations)
      .FIELD(IlqrSettings, cost_tolerance)
      .FIELD(IlqrSettings, gradient_tolerance)
      .FIELD(IlqrSettings, max_rejected_line_searches)
      .FIELD(IlqrSettings, regularization)
      .FIELD(IlqrSettings, mu_initial)
      .FIELD(IlqrSettings, mu_min)
      .FIELD(IlqrSettings, mu_max)
      .FIELD(IlqrSettings, mu_factor)
      .FIELD(IlqrSettings, line_search_steps)
      .FIELD(IlqrSettings, line_search_batch)
      .FIELD(IlqrSettings, min_improvement_ratio)
      .FIELD(IlqrSettings, max_state_norm)
      .FIELD(IlqrSettings, finite_difference)
      .FIELD(IlqrSettings, derivative_skip)
      .FIELD(IlqrSettings, derivative_interpolation_tolerance)
      .FIELD(IlqrSettings, threads)
      .FIELD(IlqrSettings, keep_iterates);
  py::class_<MujocoDynamicsSettings>(m, "MujocoDynamicsSettings", "cpp/control/mujoco/mujoco_dynamics.h")
      .def(py::init<>())
      .FIELD(MujocoDynamicsSettings, substeps)
      .FIELD(MujocoDynamicsSettings, use_transition_fd)
      .FIELD(MujocoDynamicsSettings, linearized_substeps)
      .FIELD(MujocoDynamicsSettings, ramp_ctrl)
      .FIELD(MujocoDynamicsSettings, gate_contacts);
  py::class_<ArmIkSettings>(m, "ArmIkSettings", "cpp/control/mujoco/arm_ik.h")
      .def(py::init<>())
      .FIELD(ArmIkSettings, max_iterations)
      .FIELD(ArmIkSettings, position_tolerance)
      .FIELD(ArmIkSettings, axis_tolerance)
      .FIELD(ArmIkSettings, axis_weight)
      .FIELD(ArmIkSettings, posture_weight)
      .FIELD(ArmIkSettings, damping)
      .FIELD(ArmIkSettings, limit_margin);
  py::class_<SwipeTaskSettings>(m, "SwipeTaskSettings", "cpp/control/swipe/reference.h")
      .def(py::init<>())
      .FIELD(SwipeTaskSettings, horizon)
      .FIELD(SwipeTaskSettings, knot_hover)
      .FIELD(SwipeTaskSettings, knot_touch_start)
      .FIELD(SwipeTaskSettings, knot_touch_end)
      .FIELD(SwipeTaskSettings, knot_lift)
      .FIELD(SwipeTaskSettings, swipe_length)
      .FIELD(SwipeTaskSettings, dwell_start)
      .FIELD(SwipeTaskSettings, dwell_end)
      .FIELD(SwipeTaskSettings, max_board_fraction)
      .FIELD(SwipeTaskSettings, hover_height)
      .FIELD(SwipeTaskSettings, max_approach_distance)
      .FIELD(SwipeTaskSettings, press_depth)
      .FIELD(SwipeTaskSettings, target_depth)
      .def("timed", &SwipeTaskSettings::timed, py::arg("approach_s"), py::arg("descend_s"), py::arg("contact_s"),
           py::arg("lift_s"), py::arg("hold_s"), py::arg("knot_s") = 0.012,
           "These settings with the timeline of the given phase durations (s, rounded to whole knots); the "
           "horizon is their sum.")
      .def("duration_s", &SwipeTaskSettings::duration_s, py::arg("knot_s") = 0.012,
           "The swipe's duration: horizon x knot_s.");
  py::class_<SwipeCostWeights>(m, "SwipeCostWeights", "cpp/control/swipe/cost.h")
      .def(py::init<>())
      .FIELD(SwipeCostWeights, approach)
      .FIELD(SwipeCostWeights, track)
      .FIELD(SwipeCostWeights, contact_plane)
      .FIELD(SwipeCostWeights, contact_normal)
      .FIELD(SwipeCostWeights, terminal)
      .FIELD(SwipeCostWeights, terminal_velocity)
      .FIELD(SwipeCostWeights, axis)
      .FIELD(SwipeCostWeights, velocity)
      .FIELD(SwipeCostWeights, contact_normal_velocity)
      .FIELD(SwipeCostWeights, effort)
      .FIELD(SwipeCostWeights, posture)
      .FIELD(SwipeCostWeights, force_band)
      .FIELD(SwipeCostWeights, clearance)
      .FIELD(SwipeCostWeights, penetration)
      .FIELD(SwipeCostWeights, joint_limit)
      .FIELD(SwipeCostWeights, joint_velocity);
  py::class_<SwipeCostSettings>(m, "SwipeCostSettings", "cpp/control/swipe/cost.h")
      .def(py::init<>())
      .FIELD(SwipeCostSettings, weights)
      .FIELD(SwipeCostSettings, force_min)
      .FIELD(SwipeCostSettings, force_max)
      .FIELD(SwipeCostSettings, clearance_height)
      .FIELD(SwipeCostSettings, min_penetration)
      .FIELD(SwipeCostSettings, limit_margin)
      .FIELD(SwipeCostSettings, max_joint_velocity)
      .FIELD(SwipeCostSettings, tip_body)
      .FIELD(SwipeCostSettings, tip_geom)
      .FIELD(SwipeCostSettings, screen_geom);
  py::class_<SwipePlannerSettings>(m, "SwipePlannerSettings",
                                   "Everything the swipe planner is set by (cpp/control/swipe/planner.h); the "
                                   "defaults are the planner's own, e.g. its iLQR settings are not IlqrSettings().")
      .def(py::init<>())
      .FIELD(SwipePlannerSettings, task)
      .FIELD(SwipePlannerSettings, cost)
      .FIELD(SwipePlannerSettings, dynamics)
      .FIELD(SwipePlannerSettings, ik)
      .FIELD(SwipePlannerSettings, ilqr)
      .FIELD(SwipePlannerSettings, collision_bodies)
      .FIELD(SwipePlannerSettings, reach_tolerance)
      .FIELD(SwipePlannerSettings, servo_lead_knots)
      .FIELD(SwipePlannerSettings, touchscreen)
      .FIELD(SwipePlannerSettings, validate)
      .FIELD(SwipePlannerSettings, retry_depth_factor)
      .FIELD(SwipePlannerSettings, retry_force_min)
      .FIELD(SwipePlannerSettings, retry_tracking_rms);
}

void bind_plan(py::module_& m) {
  py::class_<SwipePlan>(m, "SwipePlan", "A planned swipe: nominal trajectory, feedback gains, diagnostics.")
      .def_property_readonly("direction", [](const SwipePlan& p) { return p.reference.direction; })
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
      }, "the solve's time split and counts, for reports")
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
      .def_property_readonly("screen", [](const SwipePlan& p) { return p.reference.screen; },
                             "the ScreenFrame the swipe was planned on")
      .def_property_readonly("start_px", [](const SwipePlan& p) { return p.reference.start_px; })
      .def_property_readonly("end_px", [](const SwipePlan& p) { return p.reference.end_px; })
      .def_property_readonly("predicted_tip", [](const SwipePlan& p) { return stack3(p.predicted_tip); })
      .def_property_readonly("predicted_force", [](const SwipePlan& p) { return p.predicted_force; })
      .def_property_readonly("tip_jacobian", [](const SwipePlan& p) { return gains(p.tip_jacobian); },
                             "N+1 x 3 x 7: d tip / d q along the plan, on the planning model")
      .def_property_readonly("knot_duration", [](const SwipePlan& p) { return p.substeps * 0.002; })
      .def_property_readonly("duration_s", [](const SwipePlan& p) { return p.ilqr.u.size() * p.substeps * 0.002; },
                             "the swipe's robot time: its knots x the knot duration");

  py::class_<SwipeExecution>(m, "SwipeExecution", "What executing a plan did (cpp/control/swipe/execution.h; SI units).")
      .def_readonly("gesture", &SwipeExecution::gesture, "the first registered gesture's Direction number, or -1")
      .def_readonly("registered_intended", &SwipeExecution::registered_intended)
      .def_readonly("still_touching", &SwipeExecution::still_touching)
      .def_readonly("peak_force", &SwipeExecution::peak_force)
      .def_readonly("unsafe_force", &SwipeExecution::unsafe_force)
      .def_readonly("other_contact_steps", &SwipeExecution::other_contact_steps)
      .def_readonly("contact_steps", &SwipeExecution::contact_steps)
      .def_readonly("tracking_rms_m", &SwipeExecution::tracking_rms_m)
      .def_readonly("tracking_max_m", &SwipeExecution::tracking_max_m)
      .def_readonly("tracking_plane_rms_m", &SwipeExecution::tracking_plane_rms_m)
      .def_readonly("tracking_plane_max_m", &SwipeExecution::tracking_plane_max_m)
      .def_readonly("error", &SwipeExecution::error)
      .def_readonly("touches", &SwipeExecution::touches)
      .def_property_readonly("time", [](const SwipeExecution& e) {
        return py::array_t<double>(static_cast<py::ssize_t>(e.time.size()), e.time.data());
      }, "s, world time at each physics step")
      .def_property_readonly("tip", [](const SwipeExecution& e) { return stack3(e.tip); }, "stylus tip, each physics step")
      .def_property_readonly("force", [](const SwipeExecution& e) {
        return py::array_t<double>(static_cast<py::ssize_t>(e.force.size()), e.force.data());
      }, "N, stylus-screen normal force at each physics step")
      .def_property_readonly("qpos", [](const SwipeExecution& e) { return stack(e.qpos); },
                             "the world's qpos at the end of each knot");
}

void bind_planner(py::module_& m) {
  py::class_<BoundPlanner>(m, "SwipePlanner", "iLQR swipe planner on a World's model (cpp/control/swipe).")
      .def(py::init([](World& world, const SwipePlannerSettings& settings) {
             auto b = std::make_unique<BoundPlanner>();
             b->world = &world;
             b->planner = std::make_unique<SwipePlanner>(world.model(), settings);
             return b;
           }),
           py::arg("world"), py::arg("settings") = SwipePlannerSettings{}, py::keep_alive<1, 2>())
      .def_property_readonly("settings", [](const BoundPlanner& b) { return b.planner->settings(); })
      .def_property("screen", [](const BoundPlanner& b) { return b.screen; },
                    [](BoundPlanner& b, std::optional<baxter::sim::ScreenFrame> s) { b.screen = std::move(s); },
                    "The ScreenFrame plans are made on; None: the world's true frame at each plan.")
      .def("plan", [](BoundPlanner& b, const py::handle& direction) {
        const baxter::game::Direction d = direction_from(direction);
        const BoardRect board = board_of(*b.world);
        const baxter::sim::ScreenFrame screen = b.screen ? *b.screen : b.world->screen_frame();
        py::gil_scoped_release release;
        auto use = b.world->claim("SwipePlanner.plan");  // it reads the world's state: one thread at a time
        return b.planner->plan(b.world->data(), d, board, screen);
      }, py::arg("direction"), "Plans a swipe from the world's current state (UnreachableWaypoint if out of reach).")
      .def("replan", [](BoundPlanner& b, const SwipePlan& previous, int knots_elapsed, int max_iterations) {
        if (knots_elapsed < 0 || knots_elapsed >= static_cast<int>(previous.ilqr.u.size())) {
          throw std::invalid_argument("knots_elapsed must be in [0, horizon)");
        }
        py::gil_scoped_release release;
        auto use = b.world->claim("SwipePlanner.replan");
        return b.planner->replan(b.world->data(), previous, knots_elapsed, max_iterations);
      }, py::arg("previous"), py::arg("knots_elapsed") = 0, py::arg("max_iterations") = 3,
         "Warm re-solve from the world's current state, seeded by `previous` shifted by knots_elapsed.");

  m.def("execute", [](World& world, const SwipePlan& plan, SwipeFeedback feedback, const Eigen::Vector3d& intended_offset) {
    py::gil_scoped_release release;
    auto use = world.claim("control.execute");  // steps the world for 3 s: a second thread must not
    return execute_swipe(world, plan, feedback, intended_offset);
  }, py::arg("world"), py::arg("plan"), py::arg("feedback"), py::arg("intended_offset") = Eigen::Vector3d::Zero(),
     "Executes a plan in the world (SwipeFeedback: OPEN_LOOP, FULL u = u_bar + K (x - x_bar), or TANGENTIAL: the "
     "plan's targets corrected by the tip's lag in the glass's plane until the touch); returns the SwipeExecution (tracking measured "
     "against the plan's reference moved by intended_offset, m).");
  m.def("execute", [](World& world, const SwipePlan& plan, bool feedback, const Eigen::Vector3d& intended_offset) {
    py::gil_scoped_release release;
    auto use = world.claim("control.execute");
    return execute_swipe(world, plan, feedback, intended_offset);
  }, py::arg("world"), py::arg("plan"), py::arg("feedback") = true, py::arg("intended_offset") = Eigen::Vector3d::Zero(),
     "execute with feedback True (FULL) or False (OPEN_LOOP).");
}

void bind_ik(py::module_& m) {
  py::class_<ArmIkResult>(m, "ArmIkResult", "cpp/control/mujoco/arm_ik.h")
      .def_readonly("q", &ArmIkResult::q)
      .def_readonly("position_error", &ArmIkResult::position_error, "m")
      .def_readonly("axis_error", &ArmIkResult::axis_error)
      .def_readonly("iterations", &ArmIkResult::iterations)
      .def_readonly("converged", &ArmIkResult::converged)
      .def("__repr__", [](const ArmIkResult& r) {
        return "ArmIkResult(converged=" + std::string(r.converged ? "True" : "False") + ", position_error=" +
               std::to_string(r.position_error) + ", axis_error=" + std::to_string(r.axis_error) + ")";
      });
  py::class_<BoundIk>(m, "ArmIk",
                      "IK of a body (e.g. the stylus tip) or a camera (e.g. the hand camera: it looks along its -z) "
                      "on a World's model, with its own scratch state (cpp/control/mujoco/arm_ik.h).")
      .def(py::init([](const World& world, const std::string& frame, bool camera, const ArmIkSettings& settings) {
             auto b = std::make_unique<BoundIk>();
             b->ik = std::make_unique<ArmIk>(world.model(), frame, camera ? ArmIk::Frame::kCamera : ArmIk::Frame::kBody,
                                             settings);
             b->scratch = mj_makeData(world.model());
             if (!b->scratch) throw std::runtime_error("ArmIk: mj_makeData failed");
             return b;
           }),
           py::arg("world"), py::arg("frame") = "stylus_tip", py::arg("camera") = false,
           py::arg("settings") = ArmIkSettings{}, py::keep_alive<1, 2>())
      .def_property_readonly("lower", [](const BoundIk& b) { return b.ik->lower(); }, "joint limits less the margin")
      .def_property_readonly("upper", [](const BoundIk& b) { return b.ik->upper(); })
      .def("solve", [](BoundIk& b, const Eigen::Vector3d& position, const Eigen::Vector3d& axis, const py::handle& seed) {
        return b.ik->solve(b.scratch, position, axis, seed_of(b, seed));
      }, py::arg("position"), py::arg("axis") = Eigen::Vector3d(0, 0, -1), py::arg("seed") = py::none(),
         "Joints putting the frame at `position` with its tool axis (+z) along `axis`, near `seed` (default: mid-range).")
      .def("solve_pose", [](BoundIk& b, const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                            const py::handle& seed) {
        return b.ik->solve_pose(b.scratch, position, rotation, seed_of(b, seed));
      }, py::arg("position"), py::arg("rotation"), py::arg("seed") = py::none(),
         "Joints putting the frame at `position` with its axes along the columns of `rotation` (3x3).")
      .def("pose", [](BoundIk& b, const py::handle& q) { return b.ik->pose(b.scratch, seed_of(b, q)); }, py::arg("q"),
           "The frame's 4x4 pose at joints q.");
}

}  // namespace

void bind_control(py::module_& m) {
  py::register_exception<UnreachableWaypoint>(m, "UnreachableWaypoint", PyExc_ValueError);
  bind_settings(m);
  bind_plan(m);
  bind_planner(m);
  bind_ik(m);
}
