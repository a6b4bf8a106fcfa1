#include "control/mujoco/model_data.h"

#include <stdexcept>
#include <string>

namespace baxter::control {

void joint_limits(const mjModel* model, double margin, Eigen::VectorXd& lower, Eigen::VectorXd& upper) {
  lower = Eigen::VectorXd::Constant(model->nv, -1e10);
  upper = Eigen::VectorXd::Constant(model->nv, 1e10);
  for (int j = 0; j < model->njnt; ++j) {
    if (!model->jnt_limited[j]) continue;
    const int a = model->jnt_qposadr[j];
    lower[a] = model->jnt_range[2 * j] + margin;
    upper[a] = model->jnt_range[2 * j + 1] - margin;
  }
}

std::vector<mjData*> make_worker_data(const mjModel* model, int count, const char* who) {
  std::vector<mjData*> data;
  for (int w = 0; w < count; ++w) {
    mjData* d = mj_makeData(model);
    if (!d) {
      for (mjData* e : data) mj_deleteData(e);
      throw std::runtime_error(std::string(who) + ": mj_makeData failed");
    }
    data.push_back(d);
  }
  return data;
}

}  // namespace baxter::control
