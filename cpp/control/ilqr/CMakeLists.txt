baxter_add_library(baxter_control_ilqr DEPENDS Eigen3::Eigen Threads::Threads)
