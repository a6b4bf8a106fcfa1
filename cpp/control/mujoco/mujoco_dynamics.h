// MuJoCo as iLQR dynamics. One knot = `substeps` physics steps (6 x 2 ms = 12 ms in the project).
// State x = (qpos, qvel, ctrl) -- for the Baxter world (q, qdot, q_target) of the 7 arm joints, the
// actuators being position servos -- and control u = delta ctrl (the paper's joint-angle increments):
// over the knot the target ramps linearly from ctrl to ctrl' = ctrl + u (substep s of S applies
// ctrl + u (s+1)/S). The ramp (a first-order hold) matters in stiff contact: a target that jumps at
// every knot kicks the servo torque and makes the stylus hop off the glass for a physics step. Keeping q_target in the state makes the effort
// term R u penalise changes of the servo target, i.e. it smooths the commanded trajectory.
//
// Linearization differentiates the full physics step, contacts included: per substep by MuJoCo's
// mjd_transitionFD (one step, stage-skipping finite differences that restore the warm start between
// perturbations), chained over the substeps; or, as a reference, by the generic central/forward
// difference of the whole knot. Each worker thread owns a preallocated mjData.
//
// Gravity compensation is cpp/sim's: a process-wide mjcb_passive hook for models that ask for it
// (<numeric name="gravity_compensation">), installed by the constructor, so the planning model and
// the World step the same physics and every finite-difference perturbation sees it too.
// MuJoCo errors inside a step become a failed step (cpp/sim's call_guarded), as do MuJoCo warnings
// (bad qacc, full contact buffers), so the optimizer rejects the trajectory instead of crashing.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <functional>
#include <vector>

#include "control/mujoco/contact_gate.h"
#include "control/ilqr/dynamics.h"
#include "control/mujoco/planning_model.h"

namespace baxter::control {

struct MujocoDynamicsSettings {
  int substeps = 6;  // physics steps per knot: 6 x 2 ms = 12 ms, 250 knots = 3 s (the paper's horizon)
  // true: chained mjd_transitionFD (fast); false: Dynamics::linearize's generic FD over a whole knot.
  bool use_transition_fd = true;
  // How many of the knot's substeps get their own mjd_transitionFD; the rest reuse the last one's
  // (A_s, B_s) while the nominal still steps exactly. substeps = exact chain; 1 = six times cheaper,
  // accurate while the state changes little within 12 ms.
  int linearized_substeps = 6;
  // Ramp the target over the knot (first-order hold) instead of holding ctrl' (zero-order hold).
  bool ramp_ctrl = true;
  // Skip collision detection on the physics steps where ContactGate proves that no contact can arise
  // (a model copy with mjDSBL_CONTACT steps them), and the filtered geom pairs where only the explicit
  // <pair>s can touch (a copy without them): the same steps, bit for bit, in less time.
  bool gate_contacts = true;
};

// The servo targets ctrl clamped to the actuators' ranges, as mj_step applies them.
Eigen::VectorXd clamp_ctrl(const mjModel* model, const Eigen::VectorXd& ctrl);
// The target applied during substep s (0-based) of a knot of `substeps` that starts from target c0 with
// increment u: c0 + u (s + 1) / substeps when ramped, c0 + u when held; clamped. The planner's dynamics
// and the execution of its plans in the world step the same targets.
Eigen::VectorXd knot_ctrl(const mjModel* model, const Eigen::VectorXd& c0, const Eigen::VectorXd& u, int s,
                          int substeps, bool ramp);

class MujocoDynamics : public Dynamics {
 public:
  // The model must outlive this object and have hinge/slide joints only (nq == nv) and no actuator
  // activations (na == 0). `workers` mjData copies are allocated up front.
  MujocoDynamics(const mjModel* model, int workers, MujocoDynamicsSettings settings = {});
  ~MujocoDynamics() override;
  MujocoDynamics(const MujocoDynamics&) = delete;
  MujocoDynamics& operator=(const MujocoDynamics&) = delete;

  int state_dim() const override { return nq_ + nv_ + nu_; }
  int control_dim() const override { return nu_; }
  int max_workers() const override { return static_cast<int>(data_.size()); }

  bool step(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& x_next,
            int worker) const override;
  bool linearize(const Eigen::VectorXd& x, const Eigen::VectorXd& u, const FiniteDifferenceSettings& fd,
                 Eigen::MatrixXd& A, Eigen::MatrixXd& B, int worker) const override;

  // Plays u from x0 at physics-step resolution, calling observe(knot, substep, data) after every
  // mj_step (the data's contacts are those of that step). Returns false if a step failed.
  bool simulate(const Eigen::VectorXd& x0, const std::vector<Eigen::VectorXd>& u,
                const std::function<void(int, int, const mjData*)>& observe, int worker) const;

  const mjModel* model() const { return model_; }
  const MujocoDynamicsSettings& settings() const { return settings_; }
  bool gravity_compensation() const;
  double knot_duration() const { return settings_.substeps * model_->opt.timestep; }

  // x = (qpos, qvel, ctrl) of a MuJoCo data.
  Eigen::VectorXd state_of(const mjData* d) const;
  // Writes x into d (qpos, qvel, ctrl) and zeroes the warm start (a knot always starts from the same
  // solver state, so step() is a pure function of (x, u)); runs no physics.
  void set_state(mjData* d, const Eigen::VectorXd& x) const;
  // ctrl clamped to the actuators' ranges, as mj_step would apply it.
  Eigen::VectorXd clamp_ctrl(const Eigen::VectorXd& ctrl) const;
  // The target applied during substep s (0-based) of a knot from ctrl c0 with increment u.
  Eigen::VectorXd substep_ctrl(const Eigen::VectorXd& c0, const Eigen::VectorXd& u, int s) const;

  // Per-worker scratch (for costs that share the dynamics' data layout, e.g. to evaluate contacts).
  // Handing it out forgets the geom poses the contact gate relies on.
  mjData* data(int worker) const {
    kin_valid_.at(worker) = 0;
    return data_.at(worker);
  }

  // Physics steps a worker has taken; how many of them skipped collision detection (the gate), and
  // how many tested the explicit pairs only.
  long steps(int worker) const { return steps_.at(worker); }
  long gated_steps(int worker) const { return gated_steps_.at(worker); }
  long pairs_only_steps(int worker) const { return pairs_only_steps_.at(worker); }
  const ContactGate* contact_gate() const { return gate_.get(); }

 private:
  void check_state(const Eigen::VectorXd& x, const Eigen::VectorXd& u) const;
  // Runs `substeps` mj_step on d, each followed by on_substep(s) (may be empty); false on a MuJoCo
  // error or warning or a non-finite state.
  // Runs the knot's substeps on d from ctrl c0 with increment u (ctrl clamped); with `fd`, also
  // the chained Jacobians: Phi = d(q,v)/d(q,v)_0, Gc = d(q,v)/dc0, Gu = d(q,v)/du.
  bool step_substeps(int worker, const Eigen::VectorXd& c0, const Eigen::VectorXd& u,
                     const FiniteDifferenceSettings* fd, Eigen::MatrixXd* Phi, Eigen::MatrixXd* Gc,
                     Eigen::MatrixXd* Gu) const;
  // The model to step worker's data with now: the contact-free copy when the gate proves no
  // contact possible at the current qpos from the last recorded kinematics, the pairs-only copy when
  // only explicit pairs can touch, else the model. Counts the step.
  const mjModel* step_model(int worker) const;
  // Records that worker's geom poses are now those of its current qpos (called before a step, whose
  // kinematics pass runs at that qpos).
  void record_kinematics(int worker) const;
  // True if the last step raised a MuJoCo warning (bad qacc, full buffers): the step counts as failed.
  bool warned(int worker) const;

  const mjModel* model_;
  MujocoDynamicsSettings settings_;
  int nq_, nv_, nu_;
  std::vector<mjData*> data_;
  std::unique_ptr<ContactGate> gate_;  // null when gate_contacts is off or the gate is unusable
  ModelPtr contact_free_;              // the model with mjDSBL_CONTACT
  ModelPtr pairs_only_;                // the model with every contype/conaffinity zero (null: no <pair>s)
  mutable std::vector<std::vector<mjtNum>> kin_qpos_;  // per worker: the qpos of its geom poses
  mutable std::vector<char> kin_valid_;
  mutable std::vector<long> steps_, gated_steps_, pairs_only_steps_;
};

}  // namespace baxter::control
