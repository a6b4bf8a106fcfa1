file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(sources)
  add_library(baxter_vision STATIC ${sources})
  target_include_directories(baxter_vision PUBLIC ${CMAKE_SOURCE_DIR}/cpp)
  target_compile_options(baxter_vision PRIVATE ${BAXTER_WARNINGS})
  set(vis PUBLIC)
else()  # header-only until the folder has sources
  add_library(baxter_vision INTERFACE)
  target_include_directories(baxter_vision INTERFACE ${CMAKE_SOURCE_DIR}/cpp)
  set(vis INTERFACE)
endif()
# imgcodecs: load_bgr (tests and benchmarks read the reference screenshots).
target_link_libraries(baxter_vision ${vis} opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(baxter_vision SYSTEM ${vis} ${OpenCV_INCLUDE_DIRS})
