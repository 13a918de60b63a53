# mimic.envs.registry: env names -> factories. Each env module contributes its rows through one
# registry-<env>.cpp that is compiled only when that module is part of the build, so the
# registry never lists a name without a real env behind it.
set(_registry_sources registry.cpp)
set(_registry_deps mimic.core mimic.envs.api)
set(_registry_defs)
foreach(env reacher inverted_pendulum point_maze)
  if(TARGET mimic_envs_${env} AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/registry-${env}.cpp")
    list(APPEND _registry_sources registry-${env}.cpp)
    list(APPEND _registry_deps mimic.envs.${env})
    string(TOUPPER "${env}" _up)
    list(APPEND _registry_defs MIMIC_HAVE_ENVS_${_up})
  endif()
endforeach()
mimic_module(NAME mimic.envs.registry
  INTERFACES registry.cppm registry-types.cppm registry-factory.cppm registry-entries.cppm
  SOURCES ${_registry_sources}
  DEPS ${_registry_deps})
target_compile_definitions(mimic_envs_registry PRIVATE ${_registry_defs})
# The course's expert network (reacher course-mlp mode) is read from the source tree's test data.
target_compile_definitions(mimic_envs_registry PRIVATE MIMIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
