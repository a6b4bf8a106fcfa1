#include "control/swipe/execution.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "control/ilqr/feedback_policy.h"
#include "control/mujoco/mujoco_dynamics.h"
#include "sim/contact_force.h"
#include "sim/mujoco_errors.h"

namespace baxter::control {
namespace {

double plane_distance(const SwipeReference& r, const Eigen::Vector3d& p) {
  const Eigen::Vector3d& n = r.screen.normal;
  auto flat = [&](const Eigen::Vector3d& v) { return Eigen::Vector3d(v - n * n.dot(v)); };
  const Eigen::Vector3d a = flat(r.waypoints[1].position), b = flat(r.waypoints[3].position), q = flat(p);
  const Eigen::Vector3d ab = b - a;
  const double s = std::clamp((q - a).dot(ab) / std::max(1e-18, ab.squaredNorm()), 0.0, 1.0);
  return (a + s * ab - q).norm();
}

void check_tangential(const mjModel* m, const SwipePlan& plan, int N) {
  if (static_cast<int>(plan.tip_jacobian.size()) < N || static_cast<int>(plan.reference.phase.size()) < N) {
    throw std::invalid_argument("execute_swipe: tangential feedback needs the plan's tip Jacobians and phases (one a knot)");
  }
  if (m->nq != m->nv || m->nu != m->nv) {
    throw std::invalid_argument("execute_swipe: tangential feedback needs nq = nv = nu");
  }
  for (int i = 0; i < m->nu; ++i) {
    const int j = m->actuator_trnid[2 * i];
    if (m->actuator_trntype[i] != mjTRN_JOINT || j < 0 || m->jnt_dofadr[j] != i || m->jnt_qposadr[j] != i) {
      throw std::invalid_argument("execute_swipe: tangential feedback needs actuator i on hinge dof i");
    }
  }
  for (int t = 0; t < N; ++t) {
    if (plan.tip_jacobian[static_cast<size_t>(t)].rows() != 3 || plan.tip_jacobian[static_cast<size_t>(t)].cols() != m->nv) {
      throw std::invalid_argument("execute_swipe: the plan's tip Jacobians are not 3 x nv");
    }
  }
}

}  // namespace

SwipeExecution execute_swipe(sim::World& world, const SwipePlan& plan, SwipeFeedback feedback,
                             const Eigen::Vector3d& intended_offset) {
  SwipeExecution out;
  if (!intended_offset.allFinite()) throw std::invalid_argument("execute_swipe: intended_offset must be finite");
  const mjModel* m = world.model();
  mjData* d = world.data();
  const int N = static_cast<int>(plan.ilqr.u.size());
  if (N == 0 || plan.ilqr.x.size() != plan.ilqr.u.size() + 1 || plan.ilqr.K.size() != plan.ilqr.u.size()) {
    throw std::invalid_argument("execute_swipe: the plan has no consistent trajectory");
  }
  const int nq = m->nq, nv = m->nv, nu = m->nu;
  if (plan.ilqr.x[0].size() != nq + nv + nu) throw std::invalid_argument("execute_swipe: plan is for another model");
  const int tip_body = mj_name2id(m, mjOBJ_BODY, "stylus_tip");
  const int tip_geom = world.touchscreen().tip_geom();
  const int screen_geom = world.touchscreen().screen_geom();
  if (tip_body < 0) throw std::invalid_argument("execute_swipe: the world has no body 'stylus_tip'");
  const int substeps = plan.substeps;
  if (substeps < 1) throw std::invalid_argument("execute_swipe: plan.substeps must be >= 1");
  const Eigen::VectorXd q_start = world.measured_state().qpos;
  for (int i = 0; i < nq; ++i) {
    const double off = std::abs(q_start[i] - plan.ilqr.x[0][i]);
    if (!(off <= kMaxStartJointError)) {  // NaN too
      const char* joint = i < m->njnt ? mj_id2name(m, mjOBJ_JOINT, i) : nullptr;
      throw std::invalid_argument("execute_swipe: the arm is " + std::to_string(off) + " rad from the plan's start "
                                  "on joint " + (joint ? std::string(joint) : std::to_string(i)) + " (at most " +
                                  std::to_string(kMaxStartJointError) +
                                  "): plan from the arm's current state (SwipeController.replan)");
    }
  }
  if (feedback == SwipeFeedback::kTangential) check_tangential(m, plan, N);
  const size_t touches_before = world.touchscreen().touches().size();

  const FeedbackPolicy policy(plan.ilqr.x, plan.ilqr.u, plan.ilqr.K);
  const Eigen::Vector3d n = plan.reference.screen.normal.normalized();
  Eigen::VectorXd held = Eigen::VectorXd::Zero(nu);  // the tangential feedback's target correction
  Eigen::VectorXd x(nq + nv + nu), u(nu);
  double sq = 0, sq_plane = 0;
  try {
    for (int t = 0; t < N; ++t) {
      // What the arm's encoders say (the world's noise on them, if its reality has any), not the truth.
      const sim::WorldState measured = world.measured_state();
      x << measured.qpos, measured.qvel, measured.ctrl;
      if (feedback == SwipeFeedback::kFull) {
        policy.control(t, x, u);
      } else if (feedback == SwipeFeedback::kTangential) {
        // Until the touch: the tip's lag in the glass's plane behind where it is wanted (the plan's tip
        // moved by intended_offset), e = (I - n n^T) (offset + J (q_bar - q)), from the encoders through
        // the plan's Jacobian; the targets end the knot at the plan's plus gain J^+ e. On the glass and
        // while lifting off it: plus the correction the touch-down was made with, held (corrected there
        // too, the stick-slip of the drag made the stylus hop: two touches where open loop made one).
        const Eigen::VectorXd& xb = plan.ilqr.x[t];
        const SwipePhase phase = plan.reference.phase.at(static_cast<size_t>(t));
        if (phase != SwipePhase::kContact && phase != SwipePhase::kLift) {
          const Eigen::MatrixXd& J = plan.tip_jacobian[static_cast<size_t>(t)];
          Eigen::Vector3d e = intended_offset + J * (xb.head(nv) - x.head(nv));
          e -= n * n.dot(e);
          const Eigen::Matrix3d JJt = J * J.transpose();
          held = kTangentialGain * (J.transpose() * JJt.ldlt().solve(e));
        }
        u = plan.ilqr.u[t] + held - (x.tail(nu) - xb.tail(nu));
      } else {
        u = plan.ilqr.u[t];
      }
      const Eigen::VectorXd c0 = x.tail(nu);
      // Each knot starts from a zero solver warm start, as in the planner's dynamics: physically
      // nothing changes (the constraint solver converges either way), but the contact solution is then
      // the one the plan was validated with, to the last bit when the state is the nominal one.
      mju_zero(d->qacc_warmstart, nv);
      for (int s = 0; s < substeps; ++s) {
        // As the planner's dynamics: the target ramps from c0 to c0 + u over the knot.
        world.set_ctrl(knot_ctrl(m, c0, u, s, substeps, plan.ramp_ctrl));
        world.step(1);
        bool other = false;
        const double f = sim::pair_force(m, d, tip_geom, screen_geom, &other);
        // xpos is from this step's forward pass, the same instant as its contacts.
        const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * tip_body);
        out.time.push_back(d->time);
        out.tip.push_back(p);
        out.force.push_back(f);
        if (s + 1 == substeps) out.qpos.push_back(Eigen::Map<const Eigen::VectorXd>(d->qpos, m->nq));
        out.peak_force = std::max(out.peak_force, f);
        if (other) ++out.other_contact_steps;
        if (f > 0) {
          ++out.contact_steps;
          const Eigen::Vector3d wanted = p - intended_offset;  // = the tip against the reference moved by the offset
          const double e = plan.reference.distance_to_contact_segment(wanted);
          const double ep = plane_distance(plan.reference, wanted);
          sq += e * e;
          sq_plane += ep * ep;
          out.tracking_max_m = std::max(out.tracking_max_m, e);
          out.tracking_plane_max_m = std::max(out.tracking_plane_max_m, ep);
        }
      }
    }
  } catch (const sim::MujocoError& e) {
    out.error = e.what();
  }
  if (out.contact_steps > 0) {
    out.tracking_rms_m = std::sqrt(sq / out.contact_steps);
    out.tracking_plane_rms_m = std::sqrt(sq_plane / out.contact_steps);
  }
  const auto& all = world.touchscreen().touches();
  out.touches.assign(all.begin() + static_cast<long>(std::min(touches_before, all.size())), all.end());
  out.still_touching = world.touchscreen().touching();
  int gestures = 0;
  for (const auto& t : out.touches) {
    if (t.unsafe) out.unsafe_force = true;
    if (t.gesture != sim::kNoGesture) {
      if (gestures == 0) out.gesture = t.gesture;
      ++gestures;
    }
  }
  out.registered_intended = gestures == 1 && out.gesture == static_cast<int>(plan.reference.direction);
  return out;
}

}  // namespace baxter::control
