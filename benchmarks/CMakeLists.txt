# C++ benchmark binaries: benchmarks/cpp/bench_<name>.cpp -> bench_<name> (not tests; run by hand or
# by `baxter2048 bench`).
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/bench_*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  string(REPLACE "bench_" "" folder ${name})
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${BAXTER_WARNINGS})
  target_compile_definitions(${name} PRIVATE BAXTER_SOURCE_DIR="${BAXTER_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE baxter_${folder})
endforeach()
