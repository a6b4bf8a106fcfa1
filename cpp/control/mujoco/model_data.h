// Small pieces every user of the planning model needs the same way: its joint limits pulled in by a
// margin, and one mjData per worker thread (MuJoCo's rule: an mjData is never shared between threads).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <vector>

namespace baxter::control {

// Per dof (the model's joints are hinges: nq == nv), each limited joint's range shrunk by `margin` rad
// at both ends; unlimited joints get +-1e10.
void joint_limits(const mjModel* model, double margin, Eigen::VectorXd& lower, Eigen::VectorXd& upper);

// `count` mjData of `model`. If MuJoCo cannot allocate one, frees those made and throws
// std::runtime_error("<who>: mj_makeData failed").
std::vector<mjData*> make_worker_data(const mjModel* model, int count, const char* who);

}  // namespace baxter::control
