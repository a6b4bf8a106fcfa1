cmake_minimum_required(VERSION 3.18)
project(baxter2048 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(BAXTER_BUILD_TESTS "Build the gtest binaries and register them with ctest" ON)
option(BAXTER_ASAN "Build with AddressSanitizer" OFF)

# Warnings are errors on our code (third-party headers are included as SYSTEM).
set(BAXTER_WARNINGS -Wall -Wextra -Werror)
if(BAXTER_ASAN)
  add_compile_options(-fsanitize=address -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address)
endif()

# --- Debian's libraries (scripts/install-system-deps.sh) -------------------
find_package(Threads REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(mujoco REQUIRED)
# Debian's mujoco target names /usr/include/libqhull_r/, which exists only with libqhull-dev and is not
# needed by the public headers: keep just the include directories that exist.
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mujoco_existing "")
foreach(_dir ${_mujoco_includes})
  if(EXISTS "${_dir}")
    list(APPEND _mujoco_existing "${_dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_existing}")
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# Where the sources and the shared reference data live (tests use them).
set(BAXTER_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# One static library per folder of cpp/: the folder's *.cpp, its headers included as "<folder>/<file>.h"
# from cpp/, warnings as errors, and what it links (PUBLIC: its users link it too). Third-party include
# directories named in SYSTEM_INCLUDES are included as SYSTEM, so that their warnings are not ours.
#   baxter_add_library(<target> [DEPENDS <target or library>...] [SYSTEM_INCLUDES <dir>...])
function(baxter_add_library target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "DEPENDS;SYSTEM_INCLUDES")
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(NOT sources)
    message(FATAL_ERROR "baxter_add_library(${target}): no .cpp files in ${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
  add_library(${target} STATIC ${sources})
  target_include_directories(${target} PUBLIC ${BAXTER_SOURCE_DIR}/cpp)
  target_compile_options(${target} PRIVATE ${BAXTER_WARNINGS})
  target_link_libraries(${target} PUBLIC ${arg_DEPENDS})
  if(arg_SYSTEM_INCLUDES)
    target_include_directories(${target} SYSTEM PUBLIC ${arg_SYSTEM_INCLUDES})
  endif()
endfunction()

# The libraries, each after those it links.
add_subdirectory(cpp/game)
add_subdirectory(cpp/kinematics)
add_subdirectory(cpp/sim)
add_subdirectory(cpp/control)
add_subdirectory(cpp/vision)

# The one Python extension module.
if(SKBUILD OR BAXTER_BUILD_PYTHON)
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB BAXTER_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp)
  pybind11_add_module(_core ${BAXTER_BINDING_SOURCES})
  target_compile_options(_core PRIVATE ${BAXTER_WARNINGS})
  target_link_libraries(_core PRIVATE baxter_game baxter_kinematics baxter_sim baxter_control baxter_vision)
  install(TARGETS _core LIBRARY DESTINATION baxter2048)
endif()

if(BAXTER_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests/cpp)
  add_subdirectory(benchmarks)
endif()
