# A separate CMake project using an installed mimic as a library: the design card's "other C++
# code importing the learners as modules".
#
#   cmake --install build --prefix /opt/mimic            # from the mimic checkout
#   cmake -S examples/embed -B build-embed -G Ninja -DCMAKE_CXX_COMPILER=clang++-19 \
#         -DCMAKE_PREFIX_PATH=/opt/mimic
#   cmake --build build-embed && build-embed/embed runs/NAME/final.ckpt
#
# The installed package carries the .cppm interfaces, not prebuilt BMIs: CMake (>= 3.28) compiles
# them here, with this project's compiler, so use the same compiler mimic was built with.
cmake_minimum_required(VERSION 3.28)
project(mimic_embed LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(mimic 0.1 REQUIRED CONFIG)

add_executable(embed embed.cpp)
target_compile_options(embed PRIVATE -Wall -Wextra -Werror)
target_link_libraries(embed PRIVATE mimic::mimic_policies mimic::mimic_checkpoint mimic::mimic_core)
