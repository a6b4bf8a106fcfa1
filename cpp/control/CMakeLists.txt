# Three layers, each its own library, each linking only the one below (see README.md).
add_subdirectory(ilqr)    # baxter_control_ilqr: the generic iLQR (Eigen and threads only)
add_subdirectory(mujoco)  # baxter_control_mujoco: MuJoCo as iLQR dynamics (the only layer on MuJoCo)
add_subdirectory(swipe)   # baxter_control_swipe: the swipe task on the MuJoCo world

# cpp/control as a whole (the bindings, the benchmark): the top layer, and through it the other two.
add_library(baxter_control INTERFACE)
target_link_libraries(baxter_control INTERFACE baxter_control_swipe)
