file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(sources)
  add_library(baxter_kinematics STATIC ${sources})
  target_include_directories(baxter_kinematics PUBLIC ${CMAKE_SOURCE_DIR}/cpp)
  target_compile_options(baxter_kinematics PRIVATE ${BAXTER_WARNINGS})
  set(vis PUBLIC)
else()  # header-only until the folder has sources
  add_library(baxter_kinematics INTERFACE)
  target_include_directories(baxter_kinematics INTERFACE ${CMAKE_SOURCE_DIR}/cpp)
  set(vis INTERFACE)
endif()
# Threads: the Arm is meant to be shared between threads (tests do).
target_link_libraries(baxter_kinematics ${vis} Eigen3::Eigen ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES}
                      Threads::Threads)
target_include_directories(baxter_kinematics SYSTEM ${vis} ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
