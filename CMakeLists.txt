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
include(MimicLayers)
include(MimicDependencies)

enable_testing()

# Layers, lowest first: every modules/*, physics/*, envs/* and learners/* folder with a
# CMakeLists.txt joins, ordered by the modules it names and imports (cmake/MimicLayers.cmake), so
# adding a module or an env is adding its folder; nobody edits a list here.
mimic_discover_layers(MIMIC_LAYERS)
foreach(layer IN LISTS MIMIC_LAYERS)
  add_subdirectory(${layer})
endforeach()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()

add_subdirectory(tests)


# `cmake --install` → a find_package(mimic) package (cmake/MimicInstall.cmake; examples/embed uses it).
include(MimicInstall)
mimic_install()
