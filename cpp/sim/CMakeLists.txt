# OSMesa is linked; libEGL (MUJOCO_GL=egl) is opened at run time where its headers were found, so that
# it never shadows OSMesa in MuJoCo's choice of GL loader (see offscreen_context.cpp). baxter_game: the
# Direction the touchscreen's gestures are given in.
baxter_add_library(baxter_sim
  DEPENDS baxter_game mujoco::mujoco PkgConfig::OSMESA Eigen3::Eigen Threads::Threads ${CMAKE_DL_LIBS})
