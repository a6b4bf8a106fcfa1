#include "control/swipe/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "sim/contact_force.h"

namespace baxter::control {
namespace {

std::string format_point(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "(%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z());
  return buf;
}

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

}  // namespace

SwipeReference shift_reference(const SwipeReference& r, int k) {
  if (k < 0 || k >= static_cast<int>(r.tip.size()) - 1) {
    throw std::invalid_argument("shift_reference: knots_elapsed must be in [0, horizon)");
  }
  SwipeReference s = r;
  s.tip.erase(s.tip.begin(), s.tip.begin() + k);
  s.phase.erase(s.phase.begin(), s.phase.begin() + k);
  for (auto& w : s.waypoints) w.knot = std::max(0, w.knot - k);
  return s;
}

SwipePlanner::SwipePlanner(const mjModel* model, SwipePlannerSettings settings)
    : settings_(std::move(settings)) {
  if (!model) throw std::invalid_argument("SwipePlanner: model is null");
  planning_model_ = make_planning_model(model, settings_.collision_bodies);
  model_ = planning_model_.get();
  dynamics_ = std::make_unique<MujocoDynamics>(model_, std::max(1, settings_.ilqr.threads), settings_.dynamics);
  ik_ = std::make_unique<ArmIk>(model_, settings_.cost.tip_body, ArmIk::Frame::kBody, settings_.ik);
  scratch_ = mj_makeData(model_);
  if (!scratch_) throw std::runtime_error("SwipePlanner: mj_makeData failed");
}

SwipePlanner::~SwipePlanner() { mj_deleteData(scratch_); }

SwipePlan SwipePlanner::plan(const mjData* data, game::Direction direction, const BoardRect& board,
                             const sim::ScreenFrame& screen) {
  const auto start = std::chrono::steady_clock::now();
  SwipePlan first = plan_with(data, direction, board, screen, settings_.task, settings_.cost);
  const int d = static_cast<int>(direction);
  const double unsafe = settings_.touchscreen.unsafe_force;
  const bool first_ok = first.touch_check.intended(d, unsafe);
  if (!settings_.validate || (first_ok && first.touch_check.tracking_rms <= settings_.retry_tracking_rms)) {
    return first;
  }
  SwipeTaskSettings task = settings_.task;
  task.target_depth *= settings_.retry_depth_factor;
  SwipeCostSettings cost = settings_.cost;
  cost.force_min = std::min(settings_.retry_force_min, cost.force_max);
  SwipePlan second = plan_with(data, direction, board, screen, task, cost);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (first_ok) {
    // Valid but tracking poorly: keep whichever valid plan tracks better.
    if (second.touch_check.intended(d, unsafe) && second.touch_check.tracking_rms < first.touch_check.tracking_rms) {
      char note[160];
      std::snprintf(note, sizeof(note),
                    "first plan tracked the contact segment to %.2f mm RMS in simulation; re-planned pressing "
                    "harder (%.2f mm)", 1e3 * first.touch_check.tracking_rms, 1e3 * second.touch_check.tracking_rms);
      second.warnings.insert(second.warnings.begin(), note);
      second.solve_s = total;
      return second;
    }
    first.solve_s = total;
    return first;
  }
  if (second.touch_check.intended(d, unsafe)) {
    second.warnings.insert(second.warnings.begin(), "first attempt made no single intended gesture in simulation; "
                                                    "re-planned pressing harder");
    second.solve_s = total;
    return second;
  }
  first.warnings.push_back("a harder-pressing re-plan did not make the single intended gesture either");
  first.solve_s = total;
  return first;
}

SwipePlan SwipePlanner::plan_with(const mjData* data, game::Direction direction, const BoardRect& board,
                                  const sim::ScreenFrame& screen, const SwipeTaskSettings& task,
                                  const SwipeCostSettings& cost_settings) {
  const auto start = std::chrono::steady_clock::now();
  const Eigen::VectorXd x0 = dynamics_->state_of(data);
  const int nq = model_->nq;
  const Eigen::VectorXd q0 = x0.head(nq);
  const int N = task.horizon;

  // Where the tip and its axis are at the current joints.
  Eigen::Vector3d tip0, axis0;
  ik_->forward(scratch_, q0, tip0, axis0);
  SwipeReference ref = make_swipe_reference(screen, board, direction, tip0, task);
  const Eigen::Vector3d down = -screen.normal;

  // Reachability: each waypoint by IK, seeded by the previous one's solution.
  Eigen::VectorXd seed = q0;
  for (const Waypoint& w : ref.waypoints) {
    ArmIkResult r = ik_->solve(scratch_, w.position, down, seed);
    if (r.position_error > settings_.reach_tolerance) {
      // A poor seed (a straight, singular arm, e.g. all joints at 0) can stall the IK far from a
      // reachable point: try again from the middle of the joint ranges before calling it unreachable.
      const ArmIkResult mid = ik_->solve(scratch_, w.position, down, 0.5 * (ik_->lower() + ik_->upper()));
      if (mid.position_error < r.position_error) r = mid;
    }
    if (r.position_error > settings_.reach_tolerance) {
      char buf[160];
      std::snprintf(buf, sizeof(buf), ": the closest the stylus tip gets is %.1f mm away (axis error %.3f)",
                    1e3 * r.position_error, r.axis_error);
      throw UnreachableWaypoint(w.name, "swipe " + std::string(game::direction_name(direction)) + ": waypoint '" + w.name +
                                            "' at " + format_point(w.position) + " is out of the arm's reach" + buf);
    }
    seed = r.q;
  }

  // Reachable, but too far from where the arm is now to get there within the approach.
  const double approach = (ref.waypoints[0].position - tip0).norm();
  if (approach > task.max_approach_distance) {
    char buf[512];
    std::snprintf(buf, sizeof(buf),
                  "swipe %s: the stylus tip at %s is %.2f m from the waypoint 'hover above start' at %s; a swipe "
                  "approaches at most %.2f m (SwipeTaskSettings.max_approach_distance): move the arm near the "
                  "phone first (e.g. to sim.VIEWING_Q)",
                  game::direction_name(direction), format_point(tip0).c_str(), approach, format_point(ref.waypoints[0].position).c_str(),
                  task.max_approach_distance);
    throw std::invalid_argument(buf);
  }

  // The IK joint path along the whole reference (the posture prior and the initial guess). On the
  // approach the tool axis turns smoothly from its current direction to straight down.
  std::vector<Eigen::VectorXd> posture(N + 1);
  posture[0] = q0;
  const int kh = ref.waypoints[0].knot;
  for (int t = 1; t <= N; ++t) {
    Eigen::Vector3d axis = down;
    if (t < kh) axis = (axis0 + smoothstep(static_cast<double>(t) / kh) * (down - axis0)).normalized();
    const Eigen::Vector3d target =
        ref.phase[t] == SwipePhase::kContact ? Eigen::Vector3d(ref.tip[t] - task.target_depth * screen.normal) : ref.tip[t];
    posture[t] = ik_->solve(scratch_, target, axis, posture[t - 1]).q;
  }
  // Initial servo targets follow the IK path, leading it by the servo lag; the lead builds up a knot
  // at a time (a target that jumped the whole lead at once would kick the arm off at rest beyond
  // the joints' acceleration limits).
  std::vector<Eigen::VectorXd> u(N);
  Eigen::VectorXd target = x0.tail(model_->nu);
  for (int t = 0; t < N; ++t) {
    const int lead = std::min(settings_.servo_lead_knots, t);
    const Eigen::VectorXd next = posture[std::min(N, t + 1 + lead)];
    u[t] = next - target;
    target = next;
  }
  SwipePlan plan =
      solve(x0, std::move(ref), std::move(posture), std::move(u), settings_.ilqr.max_iterations, cost_settings);
  plan.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return plan;
}

SwipePlan SwipePlanner::replan(const mjData* data, const SwipePlan& previous, int knots_elapsed, int max_iterations) {
  if (max_iterations < 0) throw std::invalid_argument("SwipePlanner::replan: max_iterations must be >= 0");
  const auto start = std::chrono::steady_clock::now();
  const Eigen::VectorXd x0 = dynamics_->state_of(data);
  SwipeReference ref = shift_reference(previous.reference, knots_elapsed);
  std::vector<Eigen::VectorXd> posture(previous.posture.begin() + knots_elapsed, previous.posture.end());
  std::vector<Eigen::VectorXd> u(previous.ilqr.u.begin() + knots_elapsed, previous.ilqr.u.end());
  // The state's servo target may differ from the nominal's: the first increment absorbs the gap so
  // that the initial rollout starts on the previous target path.
  u[0] += previous.ilqr.x[knots_elapsed].tail(model_->nu) - x0.tail(model_->nu);
  SwipePlan plan = solve(x0, std::move(ref), std::move(posture), std::move(u), max_iterations, previous.cost_settings);
  plan.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return plan;
}

TouchCheck SwipePlanner::check_touches(const Eigen::VectorXd& x0, const std::vector<Eigen::VectorXd>& u,
                                       const SwipeReference& ref) const {
  TouchCheck c;
  const auto& cfg = settings_.touchscreen;
  const int tip = mj_name2id(model_, mjOBJ_GEOM, settings_.cost.tip_geom.c_str());
  const int screen = mj_name2id(model_, mjOBJ_GEOM, settings_.cost.screen_geom.c_str());
  const sim::ScreenFrame& sf = ref.screen;
  const int tip_body = mj_name2id(model_, mjOBJ_BODY, settings_.cost.tip_body.c_str());
  bool touching = false;
  double tracking_sq = 0;
  int contact_steps = 0;
  Eigen::Vector2d down_px(0, 0), last_px(0, 0);
  auto finish = [&] {
    touching = false;
    ++c.touches;
    const Eigen::Vector2d d = (last_px - down_px) / cfg.pixels_per_css_pixel;
    const int g = sim::Touchscreen::gesture_of(d.x(), d.y(), cfg.swipe_threshold_css);
    if (g != sim::kNoGesture) {
      if (c.gestures == 0) c.gesture = g;
      ++c.gestures;
    }
  };
  c.simulated = dynamics_->simulate(x0, u, [&](int, int, const mjData* d) {
    double f = 0;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    sim::for_each_pair_force(model_, d, tip, screen, [&](const mjContact& con, double fn) {
      f += fn;
      p += fn * Eigen::Map<const Eigen::Vector3d>(con.pos);
    });
    c.peak_force = std::max(c.peak_force, f);
    if (f > 0) {
      // As execute_swipe measures it: the tip body, this step's forward pass.
      const double e = ref.distance_to_contact_segment(Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * tip_body));
      tracking_sq += e * e;
      ++contact_steps;
      p /= f;
      const Eigen::Vector2d px = sf.world_to_pixel(p);
      if (!touching && f >= cfg.down_force) {
        touching = true;
        down_px = px;
      }
      if (touching && f >= cfg.up_force) {
        last_px = px;
        return;
      }
    }
    if (touching) finish();
  }, 0);
  c.still_touching = touching;
  c.tracking_rms = contact_steps ? std::sqrt(tracking_sq / contact_steps) : 0.0;
  return c;
}

SwipePlan SwipePlanner::solve(const Eigen::VectorXd& x0, SwipeReference reference, std::vector<Eigen::VectorXd> posture,
                              std::vector<Eigen::VectorXd> u_initial, int max_iterations,
                              const SwipeCostSettings& cost_settings) {
  SwipePlan plan;
  plan.substeps = dynamics_->settings().substeps;
  plan.ramp_ctrl = dynamics_->settings().ramp_ctrl;
  const int workers = dynamics_->max_workers();
  SwipeCost cost(model_, workers, reference, posture, cost_settings);
  plan.cost_settings = cost_settings;
  IlqrSettings is = settings_.ilqr;
  is.keep_iterates = settings_.validate;
  is.max_iterations = max_iterations;
  Ilqr solver(*dynamics_, cost, is);
  plan.ilqr = solver.solve(x0, u_initial);
  for (const auto& w : plan.ilqr.diagnostics.warnings) plan.warnings.push_back("iLQR: " + w);
  if (plan.ilqr.status != IlqrStatus::kConverged) {
    plan.warnings.push_back(std::string("iLQR stopped without converging (") + to_string(plan.ilqr.status) +
                            "); the plan is the best trajectory found");
  }
  const int direction = static_cast<int>(reference.direction);
  const double unsafe = settings_.touchscreen.unsafe_force;
  if (settings_.validate && plan.ilqr.status != IlqrStatus::kInitialRolloutFailed) {
    // The newest (cheapest) iterate whose simulation makes exactly one gesture, the intended one
    // (extra taps without a gesture leave the game alone); failing that, the last.
    const auto& iterates = plan.ilqr.iterates;
    const int last = static_cast<int>(iterates.size()) - 1;
    int best = -1;
    TouchCheck best_check;
    for (int i = last; i >= 0; --i) {
      const TouchCheck c = check_touches(x0, iterates[i], reference);
      if (i == last) plan.touch_check = c;
      if (c.intended(direction, unsafe)) {
        best = i;
        best_check = c;
        break;
      }
    }
    if (best >= 0 && best != last) {
      // Between the valid iterate and the next (invalid) one there may be a valid blend that keeps
      // most of the improvement: try u_best + a (u_next - u_best) for a = 3/4, 1/2, 1/4.
      std::vector<Eigen::VectorXd> keep = iterates[best];
      for (double a : {0.75, 0.5, 0.25}) {
        std::vector<Eigen::VectorXd> blend(keep.size());
        for (size_t t = 0; t < keep.size(); ++t) blend[t] = keep[t] + a * (iterates[best + 1][t] - keep[t]);
        const TouchCheck c = check_touches(x0, blend, reference);
        if (c.intended(direction, unsafe)) {
          keep = std::move(blend);
          best_check = c;
          char note[96];
          std::snprintf(note, sizeof(note), "blended %.2f of the way to iterate %d", a, best + 1);
          plan.warnings.push_back(note);
          break;
        }
      }
      IlqrResult chosen = solver.stabilize(x0, keep);
      char buf[200];
      std::snprintf(buf, sizeof(buf),
                    "the optimized plan made %d touch(es) / %d gesture(s) in simulation; kept iterate %d "
                    "of %d instead (%d touch(es), the intended gesture only)",
                    plan.touch_check.touches, plan.touch_check.gestures, best, last, best_check.touches);
      plan.warnings.push_back(buf);
      // Keep the solve's history and timings; take the chosen trajectory and its gains.
      chosen.cost = plan.ilqr.cost;
      chosen.iterates.clear();
      const IlqrDiagnostics solve_diag = plan.ilqr.diagnostics;
      const IlqrDiagnostics stab = chosen.diagnostics;
      chosen.diagnostics = solve_diag;
      chosen.diagnostics.time_linearize_s += stab.time_linearize_s;
      chosen.diagnostics.time_backward_s += stab.time_backward_s;
      chosen.diagnostics.time_forward_s += stab.time_forward_s;
      chosen.diagnostics.time_total_s += stab.time_total_s;
      chosen.status = plan.ilqr.status;
      plan.ilqr = std::move(chosen);
      plan.touch_check = best_check;
      plan.chosen_iterate = best;
    } else if (best < 0) {
      plan.warnings.push_back("no iterate makes exactly the intended gesture in simulation; keeping the last");
    }
    plan.ilqr.iterates.clear();
  }
  plan.reference = std::move(reference);
  plan.posture = std::move(posture);
  const auto terms = cost.breakdown(plan.ilqr.x, plan.ilqr.u);
  for (int i = 0; i < SwipeCost::kTermCount; ++i) {
    plan.cost_terms.emplace_back(SwipeCost::term_name(static_cast<SwipeCost::Term>(i)), terms[i]);
  }
  for (const auto& x : plan.ilqr.x) {
    plan.predicted_tip.push_back(cost.tip_position(x, 0));
    plan.predicted_force.push_back(cost.contact_force(x, 0));
    plan.tip_jacobian.push_back(cost.tip_jacobian(x, 0));
  }
  return plan;
}

}  // namespace baxter::control
