file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(baxter_sim STATIC ${sources})
target_include_directories(baxter_sim PUBLIC ${CMAKE_SOURCE_DIR}/cpp)
target_compile_options(baxter_sim PRIVATE ${BAXTER_WARNINGS})
# OSMesa is linked; libEGL (MUJOCO_GL=egl) is opened at run time where its headers were found, so that
# it never shadows OSMesa in MuJoCo's choice of GL loader (see offscreen_context.cpp).
target_link_libraries(baxter_sim PUBLIC mujoco::mujoco PkgConfig::OSMESA Eigen3::Eigen Threads::Threads ${CMAKE_DL_LIBS})
