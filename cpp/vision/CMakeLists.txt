file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(baxter_vision STATIC ${sources})
target_include_directories(baxter_vision PUBLIC ${CMAKE_SOURCE_DIR}/cpp)
target_compile_options(baxter_vision PRIVATE ${BAXTER_WARNINGS})
# imgcodecs: load_bgr (tests and benchmarks read the reference screenshots); calib3d: solvePnP.
target_link_libraries(baxter_vision PUBLIC opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)
target_include_directories(baxter_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
