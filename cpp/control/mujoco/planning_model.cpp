#include "control/mujoco/planning_model.h"

#include <stdexcept>

namespace baxter::control {

ModelPtr make_planning_model(const mjModel* model, const std::vector<std::string>& collision_bodies) {
  if (!model) throw std::invalid_argument("make_planning_model: model is null");
  std::vector<char> keep(model->nbody, collision_bodies.empty() ? 1 : 0);
  for (const std::string& name : collision_bodies) {
    const int id = mj_name2id(model, mjOBJ_BODY, name.c_str());
    if (id < 0) {
      throw std::invalid_argument("make_planning_model: the model has no body '" + name +
                                  "' (named in SwipePlannerSettings.collision_bodies)");
    }
    keep[id] = 1;
  }
  ModelPtr copy(mj_copyModel(nullptr, model));
  if (!copy) throw std::runtime_error("make_planning_model: mj_copyModel failed");
  for (int g = 0; g < copy->ngeom; ++g) {
    if (!keep[copy->geom_bodyid[g]]) {
      copy->geom_contype[g] = 0;
      copy->geom_conaffinity[g] = 0;
    }
  }
  return copy;
}

int count_colliding_geoms(const mjModel* model) {
  int n = 0;
  for (int g = 0; g < model->ngeom; ++g) n += (model->geom_contype[g] || model->geom_conaffinity[g]) ? 1 : 0;
  return n;
}

}  // namespace baxter::control
