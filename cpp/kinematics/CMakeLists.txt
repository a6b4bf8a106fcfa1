# Threads: the Arm is meant to be shared between threads (tests do).
baxter_add_library(baxter_kinematics
  DEPENDS Eigen3::Eigen ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES} Threads::Threads
  SYSTEM_INCLUDES ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
