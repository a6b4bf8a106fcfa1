baxter_add_library(baxter_control_mujoco DEPENDS baxter_control_ilqr baxter_sim mujoco::mujoco Eigen3::Eigen)
