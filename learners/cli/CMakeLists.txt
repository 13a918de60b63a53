# mimic.learners.cli: the testable parts of the `mimic` binary (command table, atomic output,
# JSON writer, serve protocol) — and the binary itself, built as build/mimic.
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3.10 REQUIRED)

# The dataset tools (collect/replay recording, partition :record) join once mimic.data is built.
set(_cli_interfaces cli.cppm cli-command.cppm cli-files.cppm cli-json.cppm cli-serve.cppm cli-setup.cppm)
set(_cli_sources cli-command.cpp cli-files.cpp cli-json.cpp cli-serve.cpp cli-setup.cpp)
set(_cli_deps mimic.core mimic.envs.api mimic.envs.registry)
if(TARGET mimic_data)
  list(APPEND _cli_interfaces cli-record.cppm)
  list(APPEND _cli_sources cli-record.cpp)
  list(APPEND _cli_deps mimic.data)
endif()
mimic_module(NAME mimic.learners.cli
  INTERFACES ${_cli_interfaces}
  SOURCES ${_cli_sources}
  DEPS ${_cli_deps}
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
if(TARGET mimic_data)
  target_compile_definitions(mimic_learners_cli PUBLIC MIMIC_CLI_HAVE_DATA)
endif()

# One cmd-<name>.cpp per subcommand; each registers itself, so a new subcommand is a new file.
# A command whose modules are not built yet is left out (it appears once they land).
set(_cmd_sources cmd-envs.cpp cmd-serve.cpp)
set(_cmd_libs mimic_learners_cli mimic_envs_registry)
if(TARGET mimic_envs_render AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/cmd-render.cpp")
  list(APPEND _cmd_sources cmd-render.cpp)
  list(APPEND _cmd_libs mimic_envs_render)
endif()
if(TARGET mimic_data)
  foreach(cmd collect dataset replay)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/cmd-${cmd}.cpp")
      list(APPEND _cmd_sources cmd-${cmd}.cpp)
    endif()
  endforeach()
  list(APPEND _cmd_libs mimic_data)
endif()

add_executable(mimic main.cpp ${_cmd_sources})
target_compile_options(mimic PRIVATE ${MIMIC_WARNINGS})
target_link_libraries(mimic PRIVATE ${_cmd_libs})
if(TARGET CLI11::CLI11)
  target_link_libraries(mimic PRIVATE CLI11::CLI11)
endif()
# Where a user finds it: build/mimic (README).
set_target_properties(mimic PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
