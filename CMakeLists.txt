cmake_minimum_required(VERSION 3.25)
project(saki VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SAKI_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SAKI_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(SAKI_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(mujoco REQUIRED)
find_package(PNG REQUIRED)
# OpenCV for perception only. Debian ships OpenCVConfig.cmake in the libopencv-dev metapackage,
# which pulls in every OpenCV module; the four per-module -dev packages we install have the
# headers and libraries, so find those directly.
find_path(SAKI_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs calib3d)
  find_library(SAKI_OPENCV_${module} opencv_${module} REQUIRED)
  add_library(saki_opencv_${module} INTERFACE)
  target_link_libraries(saki_opencv_${module} INTERFACE ${SAKI_OPENCV_${module}})
  target_include_directories(saki_opencv_${module} SYSTEM INTERFACE ${SAKI_OPENCV_INCLUDE_DIR})
endforeach()
find_package(GTest REQUIRED)
find_library(SAKI_EGL_LIBRARY NAMES EGL REQUIRED)
if(SAKI_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  find_package(Ceres REQUIRED)  # the whole-body benchmark's peer solver
endif()

include(cmake/saki.cmake)
enable_testing()

# The version string reported by `saki version`.
set(SAKI_ASSET_DIR "${PROJECT_SOURCE_DIR}/assets")

add_subdirectory(src/testing)
add_subdirectory(src/core)
add_subdirectory(src/perception)
add_subdirectory(src/skill)
add_subdirectory(src/scene)
add_subdirectory(src/assembly)
add_subdirectory(src/grounding)
add_subdirectory(src/robot)
add_subdirectory(src/wholebody)
add_subdirectory(src/execution)
add_subdirectory(src/sim)
add_subdirectory(src/eval)
add_subdirectory(src/cli)
add_subdirectory(examples)
if(SAKI_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Formatting is part of the test suite: clang-format --dry-run --Werror over every C++ file.
find_program(CLANG_FORMAT_PROGRAM clang-format)
if(CLANG_FORMAT_PROGRAM)
  add_test(NAME format_check
           COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${CLANG_FORMAT_PROGRAM}
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/format_check.cmake)
  set_tests_properties(format_check PROPERTIES LABELS "unit;lint")
endif()
