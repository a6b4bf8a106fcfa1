// MuJoCo as iLQR dynamics. One knot = `substeps` physics steps (6 x 2 ms = 12 ms in the project).
// State x = (qpos, qvel, ctrl) -- for the Baxter world (q, qdot, q_target) of the 7 arm joints, the
// actuators being position servos -- and control u = delta ctrl (the paper's joint-angle increments):
// ctrl' = ctrl + u is held over the knot's substeps. Keeping q_target in the state makes the effort
// term R u penalise changes of the servo target, i.e. it smooths the commanded trajectory.
//
// Linearization differentiates the full physics step, contacts included: per substep by MuJoCo's
// mjd_transitionFD (one step, stage-skipping finite differences that restore the warm start between
// perturbations), chained over the substeps; or, as a reference, by the generic central/forward
// difference of the whole knot. Each worker thread owns a preallocated mjData.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <vector>

#include "control/dynamics.h"

namespace baxter::control {

struct MujocoDynamicsSettings {
  int substeps = 6;  // physics steps per knot: 6 x 2 ms = 12 ms, 250 knots = 3 s (the paper's horizon)
  // true: chained mjd_transitionFD (fast); false: Dynamics::linearize's generic FD over a whole knot.
  bool use_transition_fd = true;
  // Apply gravity compensation as body forces m_b * (-g) at each body's centre of mass
  // (xfrc_applied), which is exact for every configuration and so differentiates correctly.
  // -1: follow the model's <numeric name="gravity_compensation"> (absent = off); 0 off; 1 on.
  int gravity_compensation = -1;
};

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

  const mjModel* model() const { return model_; }
  const MujocoDynamicsSettings& settings() const { return settings_; }
  bool gravity_compensation() const { return gravity_compensation_; }
  double knot_duration() const { return settings_.substeps * model_->opt.timestep; }

  // x = (qpos, qvel, ctrl) of a MuJoCo data.
  Eigen::VectorXd state_of(const mjData* d) const;
  // Writes x into d (qpos, qvel, ctrl) and zeroes the warm start (a knot always starts from the same
  // solver state, so step() is a pure function of (x, u)); runs no physics.
  void set_state(mjData* d, const Eigen::VectorXd& x) const;
  // The body forces that realise gravity compensation (also for a world stepping on its own).
  void apply_gravity_compensation(mjData* d) const;
  // ctrl clamped to the actuators' ranges, as mj_step would apply it.
  Eigen::VectorXd clamp_ctrl(const Eigen::VectorXd& ctrl) const;

  // Per-worker scratch (for costs that share the dynamics' data layout, e.g. to evaluate contacts).
  mjData* data(int worker) const { return data_.at(worker); }

 private:
  void check_state(const Eigen::VectorXd& x, const Eigen::VectorXd& u) const;
  bool unstable(const mjData* d, int badqacc_before) const;

  const mjModel* model_;
  MujocoDynamicsSettings settings_;
  int nq_, nv_, nu_;
  bool gravity_compensation_ = false;
  std::vector<mjData*> data_;
};

}  // namespace baxter::control
