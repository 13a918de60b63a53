cmake_minimum_required(VERSION 3.28)
project(mimic VERSION 0.1.0 LANGUAGES CXX)

# C++20 named modules need clang-19's scanner; the default build type is Release.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_CXX_SCAN_FOR_MODULES ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(MimicIsa)
include(MimicModule)
include(MimicDependencies)

enable_testing()

# Layers, lowest first. A folder joins the build as soon as it has a CMakeLists.txt, so the
# workspace grows without anyone editing this list for every module.
set(MIMIC_LAYERS
  modules/core modules/tensor modules/autodiff modules/nn modules/optim modules/dist
  modules/checkpoint modules/data modules/policies
  physics/bullet physics/box2d
  envs/api envs/reacher envs/inverted_pendulum envs/point_maze envs/registry
  envs/render
  learners/common learners/bc learners/dagger learners/reinforce learners/diffusion learners/plot learners/resume learners/cli
  bench)
foreach(layer IN LISTS MIMIC_LAYERS)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt")
    add_subdirectory(${layer})
  endif()
endforeach()

add_subdirectory(tests)


# `cmake --install` → a find_package(mimic) package (cmake/MimicInstall.cmake; examples/embed uses it).
include(MimicInstall)
mimic_install()
